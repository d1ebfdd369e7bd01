"""The on-disk response cache: a rerun with the same model, messages and parameters costs nothing.

A cache folder that cannot be made or written (read-only, or ``ONSITE_CACHE_DIR`` naming a
file) turns the cache off with one warning: answers are then asked for every time.
"""

from __future__ import annotations

import errno
import hashlib
import json
import logging
import tempfile
from pathlib import Path

from onsite import files
from onsite.cache_dirs import cache_dir
from onsite.core.documents import JsonObject
from onsite.errors import UsageError

log = logging.getLogger(__name__)
_UNWRITABLE = frozenset({errno.EACCES, errno.EPERM, errno.EROFS, errno.ENOSPC})
"""Write errors every later entry would meet too: they turn the cache off."""


def cache_key(payload: JsonObject) -> str:
    """The sha256 of a JSON payload, with sorted keys so equal requests share a key.

    Lone surrogates (undecodable input bytes) are hashed as they are, never an error.
    """
    text = json.dumps(payload, sort_keys=True, ensure_ascii=False, separators=(",", ":"))
    return hashlib.sha256(text.encode("utf-8", "surrogatepass")).hexdigest()


class ResponseCache:
    """JSON files named by request key, under ``cache_dir("llm")`` unless a folder is given."""

    def __init__(self, folder: Path | None = None) -> None:
        self._folder = folder
        self._off = False
        self._checked = False

    @property
    def folder(self) -> Path | None:
        """The cache folder, created and checked writable on first use; None if unusable."""
        if self._off:
            return None
        if not self._checked:
            try:
                if self._folder is None:
                    self._folder = cache_dir("llm")
                self._folder.mkdir(parents=True, exist_ok=True)
                tempfile.TemporaryFile(dir=self._folder).close()
            except OSError as err:
                self._turn_off(err)
                return None
            self._checked = True
        return self._folder

    def _turn_off(self, err: OSError) -> None:
        """Stop caching, with one warning that says why and what to do."""
        self._off = True
        reason = str(err.strerror or err)
        if err.filename and str(err.filename) not in reason:
            reason += f" ({err.filename})"
        log.warning("the response cache is off: %s; set ONSITE_CACHE_DIR to a writable folder,"
                    " or turn the response cache off", reason)

    def _path(self, key: str) -> Path | None:
        """Where the entry for ``key`` lives (two-level fan-out keeps folders small)."""
        folder = self.folder
        return None if folder is None else folder / key[:2] / f"{key}.json"

    def get(self, key: str) -> JsonObject | None:
        """The stored entry, or None if absent or unreadable (a corrupt entry is ignored)."""
        path = self._path(key)
        if path is None:
            return None
        try:
            entry = json.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            return None
        except (OSError, ValueError, RecursionError) as err:
            log.warning("ignoring an unreadable response-cache entry %s (%s)", path.name, err)
            return None
        return entry if isinstance(entry, dict) else None

    def put(self, key: str, entry: JsonObject) -> None:
        """Store ``entry`` atomically, so a crash never leaves a half-written file; an entry
        that cannot be written (a symbolic link in its place) is skipped with a warning, a
        folder that cannot be written to turns the cache off."""
        path = self._path(key)
        if path is None:
            return
        try:
            files.write_atomic(path, json.dumps(entry, ensure_ascii=True), "response-cache entry")
        except UsageError as err:
            cause = err.__cause__
            if isinstance(cause, OSError) and cause.errno in _UNWRITABLE:
                self._turn_off(cause)
            else:
                log.warning("could not write a response-cache entry (%s)", err)
        except ValueError as err:
            log.warning("could not write a response-cache entry (%s)", err)
