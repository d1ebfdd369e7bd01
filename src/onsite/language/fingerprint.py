"""What a GGUF file is, by content: its sha256, computed once per file version and remembered.

The response cache keys a local model by this digest, so two different files with one name
and size never share answers. Hashing a large file takes a while, so the digest is memoised
in memory and on disk, per path, size, modification time and inode.
"""

from __future__ import annotations

import hashlib
import json
import logging
import threading
from pathlib import Path

from onsite import files
from onsite.errors import UsageError

log = logging.getLogger(__name__)
_memo: dict[tuple[str, int, int, int], str] = {}
_lock = threading.Lock()
MAGIC = b"GGUF"


def check_gguf(path: Path) -> None:
    """UsageError unless ``path`` is a readable file that starts like a GGUF model."""
    try:
        with path.open("rb") as handle:
            head = handle.read(len(MAGIC))
    except OSError as err:
        raise UsageError(f"cannot read the GGUF file {path.name}: {err.strerror or err}; check"
                         " the path in local:PATH.gguf", param="model") from None
    if head != MAGIC:
        raise UsageError(f"{path.name} is not a GGUF model file (it does not start with"
                         " 'GGUF'); give local:PATH.gguf a GGUF file", param="model")


def file_digest(path: Path, memo_folder: Path | None = None) -> str:
    """The sha256 of ``path``'s content, memoised per path+size+mtime+inode."""
    stat = path.stat()
    version = (str(path.resolve()), stat.st_size, stat.st_mtime_ns, stat.st_ino)
    with _lock:
        known = _memo.get(version)
    if known is None:
        known = _remembered(version, memo_folder) or _hash(path)
        _remember(version, known, memo_folder)
        with _lock:
            _memo[version] = known
    return known


def _hash(path: Path) -> str:
    """Hash the whole file (about 1 s per GB)."""
    try:
        with path.open("rb") as handle:
            return hashlib.file_digest(handle, "sha256").hexdigest()
    except OSError as err:
        raise UsageError(f"cannot read the GGUF file {path.name}: {err.strerror or err}") from None


def _entry(version: tuple[str, int, int, int], folder: Path) -> Path:
    """Where the digest of one file version is remembered on disk."""
    name = hashlib.sha256(json.dumps(version).encode("utf-8", "surrogatepass")).hexdigest()
    return folder / f"{name[:32]}.json"


def _remembered(version: tuple[str, int, int, int], folder: Path | None) -> str | None:
    """A digest remembered on disk for this file version, or None."""
    if folder is None:
        return None
    try:
        data = json.loads(_entry(version, folder).read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return None
    digest = data.get("sha256") if isinstance(data, dict) else None
    ok = isinstance(digest, str) and len(digest) == 64 and data.get("version") == list(version)
    return digest if ok else None


def _remember(version: tuple[str, int, int, int], digest: str, folder: Path | None) -> None:
    """Write the digest to disk (best effort: a read-only folder only costs a rehash)."""
    if folder is None:
        return
    record = json.dumps({"version": list(version), "sha256": digest})
    try:
        files.write_atomic(_entry(version, folder), record, "model digest")
    except UsageError as err:
        log.debug("could not remember the digest of %s: %s", Path(version[0]).name, err)
