"""The on-disk response cache: a rerun with the same model, messages and parameters costs nothing."""

from __future__ import annotations

import hashlib
import json
import logging
import os
import tempfile
from pathlib import Path
from typing import Any

from onsite.cache import cache_dir

log = logging.getLogger(__name__)


def cache_key(payload: dict[str, Any]) -> str:
    """The sha256 of a JSON payload, with sorted keys so equal requests share a key."""
    text = json.dumps(payload, sort_keys=True, ensure_ascii=False, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8")).hexdigest()


class ResponseCache:
    """JSON files named by request key, under ``cache_dir("llm")`` unless a folder is given."""

    def __init__(self, folder: Path | None = None) -> None:
        self._folder = folder

    @property
    def folder(self) -> Path:
        """The cache folder, created on first use."""
        if self._folder is None:
            self._folder = cache_dir("llm")
        self._folder.mkdir(parents=True, exist_ok=True)
        return self._folder

    def _path(self, key: str) -> Path:
        """Where the entry for ``key`` lives (two-level fan-out keeps folders small)."""
        return self.folder / key[:2] / f"{key}.json"

    def get(self, key: str) -> dict[str, Any] | None:
        """The stored entry, or None if absent or unreadable (a corrupt entry is ignored)."""
        path = self._path(key)
        try:
            entry = json.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            return None
        except (OSError, ValueError):
            log.warning("ignoring a corrupt response-cache entry %s", path.name)
            return None
        return entry if isinstance(entry, dict) else None

    def put(self, key: str, entry: dict[str, Any]) -> None:
        """Store ``entry`` atomically, so a crash never leaves a half-written file."""
        path = self._path(key)
        path.parent.mkdir(parents=True, exist_ok=True)
        handle, tmp = tempfile.mkstemp(dir=path.parent, suffix=".tmp")
        try:
            with os.fdopen(handle, "w", encoding="utf-8") as out:
                json.dump(entry, out, ensure_ascii=False)
            os.replace(tmp, path)
        except OSError:
            log.warning("could not write a response-cache entry", exc_info=True)
            Path(tmp).unlink(missing_ok=True)
