"""Deadlines for model calls: one per call, covering every attempt, backoff and byte read."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from typing import TypeVar, cast

from onsite.core.documents import JsonObject

T = TypeVar("T")
MAX_TIMEOUT = 86_400.0
"""The longest timeout of a model call (a day); a longer one overflows the platform's timers."""


class DeadlinePassed(Exception):
    """The call's deadline passed before the work finished (backends turn it into ModelTimeout)."""


def check_timeout(seconds: float | None) -> float | None:
    """A timeout as given, or ValueError unless it is a positive finite number (or None)."""
    if seconds is None:
        return None
    if isinstance(seconds, bool) or not isinstance(seconds, int | float):
        raise ValueError(f"a timeout must be a number of seconds, not {seconds!r}")
    if not 0 < seconds <= MAX_TIMEOUT:  # NaN and infinities fail too
        raise ValueError(f"a timeout must be a positive number of seconds up to {MAX_TIMEOUT:g}, "
                         f"not {seconds!r}")
    return float(seconds)


def run_within(work: Callable[[], T], seconds: float, *, name: str = "onsite-model-call") -> T:
    """``work()`` in a daemon thread; DeadlinePassed if it has not finished in ``seconds``.

    The thread is abandoned, not killed: the caller must cut what it waits on (close the
    connection) so that it ends. A daemon thread never keeps the process alive.
    """
    done = threading.Event()
    box: JsonObject = {}

    def run() -> None:
        try:
            box["value"] = work()
        except BaseException as err:  # handed to the waiting caller
            box["error"] = err
        finally:
            done.set()

    threading.Thread(target=run, name=name, daemon=True).start()
    if not done.wait(max(0.0, seconds)):
        raise DeadlinePassed(f"no answer within {seconds:g} s")
    if "error" in box:
        raise box["error"]
    return cast(T, box["value"])


class CallTimer:
    """The deadline of the call in progress, as a monotonic time (None: no deadline)."""

    def __init__(self) -> None:
        self.until: float | None = None

    def start(self, seconds: float | None) -> None:
        """Begin a call that must end within ``seconds`` (None: no deadline)."""
        self.until = None if seconds is None else time.monotonic() + seconds

    def stop(self) -> None:
        """The call ended."""
        self.until = None

    def remaining(self) -> float | None:
        """Seconds left before the deadline (never negative), or None without one."""
        return None if self.until is None else max(0.0, self.until - time.monotonic())

    def passed(self) -> bool:
        """Whether the deadline has passed."""
        return self.until is not None and time.monotonic() >= self.until
