"""Every file onsite writes: whole or not at all, and never through a symbolic link.

``write_atomic`` (and ``atomic_output``, for a writer that streams) writes a temporary file in
the target's folder and renames it over the target, so a crash or an error mid-write leaves the
old file as it was; ``open_append`` and ``open_output`` open a log in place. All of them refuse
a path that is a symbolic link (``O_NOFOLLOW`` where the file is opened in place: a link made
after the check is refused too), and every failure is one ``UsageError`` line.
"""

from __future__ import annotations

import contextlib
import errno
import os
import secrets
from collections.abc import Iterator
from pathlib import Path
from typing import BinaryIO, TextIO

from onsite.errors import UsageError

PUBLIC, PRIVATE = 0o666, 0o600
"""A new file's mode before the umask: anyone may read it, or only its owner (keys, tokens)."""
_NOFOLLOW = getattr(os, "O_NOFOLLOW", 0)
"""Opening a symbolic link fails (ELOOP) where the system has the flag."""


def refuse_link(path: Path, param: str | None = None) -> None:
    """A usage error when ``path`` is a symbolic link (writing would change the link's target)
    or a folder."""
    if path.is_symlink():
        raise UsageError(f"{path} is a symbolic link: give the file itself", param=param)
    if path.is_dir():
        raise UsageError(f"{path} is a folder: give a file name", param=param)


def _cannot(path: Path, what: str, err: OSError, param: str | None) -> UsageError:
    if err.errno == errno.ELOOP:  # O_NOFOLLOW met a link made after the check
        return UsageError(f"{path} is a symbolic link: give the file itself", param=param)
    return UsageError(f"cannot write the {what} to {path} ({err.strerror or err})", param=param)


@contextlib.contextmanager
def atomic_output(path: Path, what: str = "file", param: str | None = None,
                  mode: int = PUBLIC) -> Iterator[BinaryIO]:
    """A binary file to write ``path``'s new content to; it replaces ``path`` when the block
    ends without an error, and is removed otherwise (``path`` left as it was). A device or a
    pipe (``/dev/null``, a FIFO) is written in place: it cannot be replaced."""
    refuse_link(path, param)
    if path.exists() and not path.is_file():
        with _in_place(path, 0, what, param, mode) as out:
            yield out
        return
    tmp = path.with_name(f".{path.name}.{secrets.token_hex(4)}.tmp")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | _NOFOLLOW, mode)
    except OSError as err:
        raise _cannot(path, what, err, param) from err
    try:
        with os.fdopen(fd, "wb") as out:
            yield out
            out.flush()
            os.fsync(out.fileno())
        os.replace(tmp, path)  # a rename replaces a link made meanwhile, never its target
    except OSError as err:
        raise _cannot(path, what, err, param) from err
    finally:
        with contextlib.suppress(OSError):
            os.unlink(tmp)


def write_atomic(path: Path, data: bytes | str, what: str = "file", param: str | None = None,
                 mode: int = PUBLIC) -> Path:
    """Write ``data`` (text as UTF-8) to ``path`` in one step: readers see the old file or the
    new one, never part of one."""
    with atomic_output(path, what, param, mode) as out:
        out.write(data.encode("utf-8") if isinstance(data, str) else data)
    return path


def create_once(path: Path, data: str, what: str = "file", mode: int = PRIVATE) -> bool:
    """Write ``data`` at ``path`` unless a file is there already (a concurrent maker's wins,
    never half a file); whether this call made it."""
    refuse_link(path)
    tmp = path.with_name(f".{path.name}.{secrets.token_hex(4)}.tmp")
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd = os.open(tmp, os.O_WRONLY | os.O_CREAT | os.O_EXCL | _NOFOLLOW, mode)
        with os.fdopen(fd, "w", encoding="utf-8") as out:
            out.write(data)
        os.link(tmp, path)  # atomic and exclusive: never follows or replaces what is there
        return True
    except FileExistsError:
        return False
    except OSError as err:
        raise _cannot(path, what, err, None) from err
    finally:
        with contextlib.suppress(OSError):
            os.unlink(tmp)



def _open_in_place(path: Path, flags: int, what: str, param: str | None, mode: int) -> int:
    refuse_link(path, param)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        return os.open(path, os.O_WRONLY | os.O_CREAT | _NOFOLLOW | flags, mode)
    except OSError as err:
        raise _cannot(path, what, err, param) from err


@contextlib.contextmanager
def _in_place(path: Path, flags: int, what: str, param: str | None, mode: int) -> Iterator[BinaryIO]:
    """``path`` opened in place, every write failure one line."""
    try:
        with os.fdopen(_open_in_place(path, flags, what, param, mode), "wb") as out:
            yield out
    except OSError as err:
        raise _cannot(path, what, err, param) from err


def open_append(path: Path, what: str = "file", param: str | None = None,
                mode: int = PUBLIC) -> TextIO:
    """``path`` opened to append UTF-8 lines (created when absent), refused if it is a link."""
    fd = _open_in_place(path, os.O_APPEND, what, param, mode)
    return os.fdopen(fd, "a", encoding="utf-8")


def open_output(path: Path, what: str = "file", param: str | None = None,
                mode: int = PUBLIC) -> BinaryIO:
    """``path`` emptied and opened to write in place (a log another process fills), refused if
    it is a link."""
    fd = _open_in_place(path, os.O_TRUNC, what, param, mode)
    return os.fdopen(fd, "wb")
