"""One service per data folder: ``serve.pid`` holds the running service's PID under an
exclusive lock (released by the system however the process ends, SIGKILL included), so a
second `onsite serve` on the same task database is refused instead of racing the first."""

from __future__ import annotations

import contextlib
import fcntl
import os
from pathlib import Path

from onsite.errors import UsageError

PID_FILE = "serve.pid"


class DataLock:
    """Held while the service runs; ``release`` (or the process's end) lets another start."""

    def __init__(self, data: Path) -> None:
        self.path = data / PID_FILE
        try:
            data.mkdir(parents=True, exist_ok=True)
            self.fd = os.open(self.path, os.O_RDWR | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0), 0o600)
        except OSError as err:
            raise UsageError(f"{self.path}: cannot take the service's folder ({err.strerror or err})",
                             param="data") from None
        try:
            fcntl.flock(self.fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError:
            other = os.read(self.fd, 32).decode(errors="replace").strip() or "?"
            os.close(self.fd)
            raise UsageError(f"another onsite serve (pid {other}) uses {data}: stop it, or give "
                             "another --data folder", param="data") from None
        os.ftruncate(self.fd, 0)
        os.write(self.fd, f"{os.getpid()}\n".encode())

    def release(self) -> None:
        with contextlib.suppress(OSError):
            os.ftruncate(self.fd, 0)
            os.close(self.fd)
