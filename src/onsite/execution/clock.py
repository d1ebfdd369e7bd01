"""Clocks for the executor: what time is, and whose turn it is.

Every robot loop is an asyncio task that asks the clock for its turn before each skill call.
``SimulatedClock`` runs in virtual time: one robot acts at a time, and when every robot waits
it jumps to the earliest wake-up (ties by robot order), so runs are exact and deterministic.
``WallClock`` runs in real time: robots act concurrently and timestamps are seconds since the
run started (``started_at``, in epoch seconds).
"""

from __future__ import annotations

import asyncio
import heapq
import time
from abc import ABC, abstractmethod
from typing import ClassVar

from onsite.core.numbers import MAX_RUN_SECONDS
from onsite.core.skills import Outcome
from onsite.execution.trace import ClockKind


class Clock(ABC):
    """Turns and timestamps for a set of robot loops (``start`` once per run); ``kind`` says
    whether its seconds are simulated or the wall's."""

    kind: ClassVar[ClockKind] = "wall"

    def __init__(self) -> None:
        self._order: dict[str, int] = {}

    def start(self, robots: list[str]) -> None:
        """Begin a run with these robots (their order breaks ties)."""
        self._order = {r: i for i, r in enumerate(robots)}

    @abstractmethod
    def now(self) -> float:
        """The current time of the run, in seconds."""

    def started_at(self) -> float | None:
        """When the run began in epoch seconds (None: the clock is not the wall's)."""
        return None

    @abstractmethod
    async def turn(self, robot: str, at: float | None) -> bool:
        """Wait until ``robot`` may act at time ``at`` (None: idle until woken).
        False means the run is over (every robot idle)."""

    @abstractmethod
    def wake(self, robot: str, at: float) -> None:
        """Give an idle robot a turn at time ``at`` (it received new work)."""

    @abstractmethod
    def finish(self, robot: str) -> None:
        """The robot's loop has ended for good (halted or crashed)."""

    @abstractmethod
    def end_of(self, start: float, outcome: Outcome) -> float:
        """When a call that started at ``start`` ended."""


class SimulatedClock(Clock):
    """Virtual time: one robot acts at a time, in time order, ties by robot order."""

    kind: ClassVar[ClockKind] = "simulated"

    def __init__(self) -> None:
        super().__init__()
        self._now = 0.0
        self._heap: list[tuple[float, int, str]] = []
        self._waiting: dict[str, asyncio.Future[bool]] = {}
        self._parked: set[str] = set()
        self._running = 0

    def start(self, robots: list[str]) -> None:
        super().start(robots)
        self._now, self._heap, self._waiting, self._parked = 0.0, [], {}, set()
        self._running = len(robots)

    def now(self) -> float:
        return self._now

    async def turn(self, robot: str, at: float | None) -> bool:
        future: asyncio.Future[bool] = asyncio.get_running_loop().create_future()
        self._waiting[robot] = future
        if at is None:
            self._parked.add(robot)
        else:
            heapq.heappush(self._heap, (at, self._order[robot], robot))
        self._running -= 1
        self._dispatch()
        return await future

    def wake(self, robot: str, at: float) -> None:
        if robot in self._parked:
            self._parked.discard(robot)
            heapq.heappush(self._heap, (at, self._order[robot], robot))

    def finish(self, robot: str) -> None:
        self._running -= 1
        self._dispatch()

    def end_of(self, start: float, outcome: Outcome) -> float:
        return start + max(outcome.duration, 0.0)

    def _dispatch(self) -> None:
        """When nobody is acting, let the earliest robot act; with none left, end the run."""
        if self._running > 0:
            return
        if self._heap:
            at, _, robot = heapq.heappop(self._heap)
            self._now = max(self._now, at)
            self._running = 1
            self._waiting.pop(robot).set_result(True)
            return
        for robot in list(self._parked):
            self._waiting.pop(robot).set_result(False)
        self._parked.clear()


class WallClock(Clock):
    """Real time: robots act concurrently; time is seconds since the run started."""

    def __init__(self) -> None:
        super().__init__()
        self._t0, self._epoch = time.monotonic(), time.time()
        self._idle: dict[str, asyncio.Future[bool]] = {}
        self._active: set[str] = set()

    def start(self, robots: list[str]) -> None:
        super().start(robots)
        self._t0, self._epoch = time.monotonic(), time.time()
        self._idle, self._active = {}, set(robots)

    def now(self) -> float:
        return time.monotonic() - self._t0

    def started_at(self) -> float | None:
        return round(self._epoch, 6)

    async def turn(self, robot: str, at: float | None) -> bool:
        if at is not None:
            return True
        future: asyncio.Future[bool] = asyncio.get_running_loop().create_future()
        self._idle[robot] = future
        self._active.discard(robot)
        self._end_if_all_idle()
        return await future

    def wake(self, robot: str, at: float) -> None:
        future = self._idle.pop(robot, None)
        if future is not None and not future.done():
            self._active.add(robot)
            future.set_result(True)

    def finish(self, robot: str) -> None:
        self._active.discard(robot)
        self._end_if_all_idle()

    def end_of(self, start: float, outcome: Outcome) -> float:
        return min(self.now(), MAX_RUN_SECONDS)  # reached only by a run of 31 years

    def _end_if_all_idle(self) -> None:
        if self._active:
            return
        for future in self._idle.values():
            if not future.done():
                future.set_result(False)
        self._idle.clear()
