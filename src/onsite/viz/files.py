"""Writing a view (a recording, a page) to the file a user named, with every failure one line."""

from __future__ import annotations

import contextlib
from pathlib import Path

from onsite.errors import UsageError


def write_view(path: Path, data: bytes, what: str, example: str, param: str) -> Path:
    """Write ``data`` (the whole ``what``, made in memory first) to ``path``: a folder, a full
    disk or a device that refuses it is one UsageError line, and a partial file is removed."""
    if path.is_dir():
        raise UsageError(f"{path} is a folder; give a file name for the {what}, e.g. {example}", param=param)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        with path.open("wb") as f:
            f.write(data)
    except OSError as err:
        if path.is_file():
            with contextlib.suppress(OSError):
                path.unlink()
        raise UsageError(f"cannot write the {what} to {path} ({err.strerror or err})",
                         param=param) from err
    return path
