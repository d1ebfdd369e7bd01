"""Writing a view (a recording, a page) to the file a user named, with every failure one line."""

from __future__ import annotations

from pathlib import Path

from onsite.errors import UsageError
from onsite.files import write_atomic


def write_view(path: Path, data: bytes, what: str, example: str, param: str) -> Path:
    """Write ``data`` (the whole ``what``, made in memory first) to ``path`` atomically: a folder,
    a symbolic link, a full disk or a device that refuses it is one UsageError line, and the file
    that was there is left as it was."""
    if path.is_dir() and not path.is_symlink():
        raise UsageError(f"{path} is a folder; give a file name for the {what}, e.g. {example}", param=param)
    return write_atomic(path, data, what, param)
