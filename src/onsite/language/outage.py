"""Failing fast while a model server is down, so one outage costs one deadline, not one per call."""

from __future__ import annotations

import threading
import time

from onsite.language.errors import ModelError, ModelTimeout, ModelUnavailable

NOT_ASKED = "[not asked again after this failure]"


class Outage:
    """Remembers the last unreachable or hung-server failure for ``cooldown`` seconds.

    Within that time a call fails at once with the same kind of error instead of waiting
    for the server again; a success, or the end of the cooldown, forgets the failure.
    """

    def __init__(self, cooldown: float | None) -> None:
        self.cooldown = cooldown
        self._lock = threading.Lock()
        self._failure: ModelError | None = None
        self._at = 0.0

    def check(self) -> None:
        """Raise the remembered failure again while the cooldown lasts."""
        with self._lock:
            failure, at = self._failure, self._at
        if failure is None or self.cooldown is None:
            return
        ago = time.monotonic() - at
        if ago >= self.cooldown:
            return
        raise type(failure)(f"{failure} {NOT_ASKED} ({ago:.0f} s ago; next try in"
                            f" {self.cooldown - ago:.0f} s)")

    def note(self, err: BaseException) -> None:
        """Remember ``err`` if it says the server is down or hung."""
        if self.cooldown is not None and isinstance(err, ModelUnavailable | ModelTimeout):
            with self._lock:
                self._failure, self._at = err, time.monotonic()

    def clear(self) -> None:
        """The server answered: forget any failure."""
        with self._lock:
            self._failure = None
