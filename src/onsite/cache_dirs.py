"""Where onsite keeps its on-disk caches (learned knowledge, model responses)."""

from __future__ import annotations

import os
from pathlib import Path


def cache_dir(kind: str) -> Path:
    """The cache folder for ``kind``: ``$ONSITE_CACHE_DIR/kind``, else the user's cache home.

    OSError (with the folder in its message) when it cannot be made, e.g. when
    ``ONSITE_CACHE_DIR`` names a file; callers then go on without a cache.
    """
    root = os.environ.get("ONSITE_CACHE_DIR")
    base = Path(root) if root else Path(os.environ.get("XDG_CACHE_HOME", Path.home() / ".cache")) / "onsite"
    path = base / kind
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as err:
        raise OSError(err.errno, f"{err.strerror or err} ({path})") from None
    return path
