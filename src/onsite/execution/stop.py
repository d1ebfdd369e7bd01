"""Stopping a run: set once (by a signal, a caller, a service's cancel), every robot stops
starting calls, every call in flight is cancelled, nothing is handed over."""

from __future__ import annotations

import asyncio
import logging
import signal
from types import TracebackType

log = logging.getLogger(__name__)


class Stop:
    """Set once to end a run; ``reason`` says by what (``SIGINT``, ``cancelled by the user``).

    Made anywhere; its future belongs to the loop that first asks for it (the run's)."""

    def __init__(self) -> None:
        self.reason = ""
        self._set = False
        self._future: asyncio.Future[None] | None = None

    @property
    def future(self) -> asyncio.Future[None]:
        """Done once the stop is set (on the running loop)."""
        if self._future is None:
            self._future = asyncio.get_running_loop().create_future()
            if self._set:
                self._future.set_result(None)
        return self._future

    def set(self, reason: str = "stopped") -> None:
        """Stop the run (the first reason is kept)."""
        if self._set:
            return
        self._set, self.reason = True, reason
        if self._future is not None and not self._future.done():
            self._future.set_result(None)

    def is_set(self) -> bool:
        return self._set


class Interrupts:
    """While entered (on the run's loop), SIGINT and SIGTERM set ``stop`` (the run ends with its
    partial result); a second signal gets its default action."""

    def __init__(self, stop: Stop) -> None:
        self.stop = stop
        self._loop: asyncio.AbstractEventLoop | None = None

    def __enter__(self) -> Interrupts:
        self._loop = asyncio.get_running_loop()
        for sig in (signal.SIGINT, signal.SIGTERM):
            self._loop.add_signal_handler(sig, self._on, sig)
        return self

    def _on(self, sig: signal.Signals) -> None:
        if self.stop.is_set():
            self._restore()
            signal.raise_signal(sig)
            return
        log.warning("%s: cancelling every call in flight, then writing the partial result", sig.name)
        self.stop.set(sig.name)

    def _restore(self) -> None:
        if self._loop is not None:
            for sig in (signal.SIGINT, signal.SIGTERM):
                self._loop.remove_signal_handler(sig)
            self._loop = None

    def __exit__(self, kind: type[BaseException] | None, err: BaseException | None,
                 tb: TracebackType | None) -> None:
        self._restore()


def stop_on_signals() -> asyncio.Event:
    """An event set by SIGTERM or SIGINT: a server process's clean stop (on the running loop)."""
    stop = asyncio.Event()
    loop = asyncio.get_running_loop()
    for sig in (signal.SIGTERM, signal.SIGINT):
        loop.add_signal_handler(sig, stop.set)
    return stop
