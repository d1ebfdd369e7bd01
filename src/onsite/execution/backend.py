"""Robot backends: what executes one skill call on one robot.

``RobotBackend`` has an async lifecycle (``setup``, ``execute``, ``cancel``, ``close``); only
``execute`` is required; ``progress()`` says how far the call in progress is, when the robot
tells. A robot with a plain blocking API implements ``BlockingRobotBackend``
instead, and ``as_async`` runs it in a worker thread so the other robots keep going. A ROS robot
implements ``execute`` by sending the call to its behaviour engine and awaiting succeeded/failed.
"""

from __future__ import annotations

import asyncio
import contextlib
import math
import numbers
import threading
from abc import ABC, abstractmethod
from collections.abc import Callable, Mapping
from dataclasses import dataclass

from onsite.core.skills import Outcome, Pose, Skill, SkillCall


@dataclass(frozen=True)
class Whereabouts:
    """Where a robot is and what it holds, as its backend last knew (None, (): it does not say)."""

    room: str | None = None
    held: tuple[str, ...] = ()


MAX_REMAINING = 86_400.0
"""Seconds or metres left that a progress report may say; more is not believed (not said)."""


@dataclass(frozen=True)
class Progress:
    """How far the call in progress is, as the robot itself says (None: it does not say):
    ``done`` the fraction of it, ``remaining`` seconds and ``distance`` metres still to go."""

    done: float | None = None
    remaining: float | None = None
    distance: float | None = None

    @classmethod
    def said(cls, done: float | None = None, remaining: float | None = None,
             distance: float | None = None) -> Progress:
        """A progress from a robot's numbers, each kept only when it is a finite number in
        range (``done`` in 0..1, the others 0..``MAX_REMAINING``): a robot's report is untrusted."""
        return cls(_within(done, 1.0), _within(remaining, MAX_REMAINING), _within(distance, MAX_REMAINING))


def _within(value: float | None, most: float) -> float | None:
    """``value`` as a float when it is finite and in 0..``most``, else None."""
    if not isinstance(value, numbers.Real) or isinstance(value, bool):
        return None
    number = float(value)
    return number if math.isfinite(number) and 0.0 <= number <= most else None


class RobotBackend(ABC):
    """Executes skill calls on one robot; connecting happens in ``setup()``, not the constructor.

    Optional, each with a default: ``expected`` (the wall seconds each skill is expected to take,
    for the fleet's deadlines), ``whereabouts()`` (for the robot's status), ``progress()`` (for
    its heartbeats) and ``execute_call`` (a backend that keeps call ids, to apply each at most
    once)."""

    robot: str
    expected: Mapping[Skill, float] | None = None
    """Wall seconds each skill is expected to take (None: not known; the fleet's defaults)."""
    capacity: int | None = None
    """How many objects the robot holds at once (None: as its site says)."""
    places: Mapping[str, Pose] | None = None
    """Poses of places as the robot's own config names them (None: it names none); a place its
    knowledge knows by name alone is driven to there."""

    def whereabouts(self) -> Whereabouts:
        """Where the robot is and what it holds, as last known (not said, by default)."""
        return Whereabouts()

    def progress(self) -> Progress:
        """How far the call in progress is, as the robot says (nothing said, by default)."""
        return Progress()

    async def execute_call(self, call_id: str, call: SkillCall, since: float | None = None) -> Outcome:
        """Execute call ``call_id``, which arrived at ``since`` (monotonic seconds, from which
        its time runs); by default ``execute``."""
        return await self.execute(call)

    async def setup(self) -> None:  # noqa: B027  (optional hook)
        """Connect to the robot (nothing to do by default)."""

    @abstractmethod
    async def execute(self, call: SkillCall) -> Outcome:
        """Run one skill call to its end and say how it went (and, simulated, how long it took)."""

    async def cancel(self) -> None:  # noqa: B027  (optional hook)
        """Abort the call in progress (its deadline passed)."""

    async def close(self) -> None:  # noqa: B027  (optional hook)
        """Disconnect (nothing to do by default)."""


class BlockingRobotBackend(ABC):
    """The synchronous form of a backend: ``execute`` blocks until the skill has ended
    (``expected`` and ``whereabouts()`` as for ``RobotBackend``)."""

    robot: str
    expected: Mapping[Skill, float] | None = None
    capacity: int | None = None
    places: Mapping[str, Pose] | None = None

    def whereabouts(self) -> Whereabouts:
        """Where the robot is and what it holds, as last known (not said, by default)."""
        return Whereabouts()

    def progress(self) -> Progress:
        """How far the call in progress is, as the robot says (nothing said, by default)."""
        return Progress()

    def setup(self) -> None:  # noqa: B027  (optional hook)
        """Connect to the robot (nothing to do by default)."""

    @abstractmethod
    def execute(self, call: SkillCall) -> Outcome:
        """Run one skill call to its end and say how it went."""

    def close(self) -> None:  # noqa: B027  (optional hook)
        """Disconnect (nothing to do by default)."""


class ThreadedBackend(RobotBackend):
    """A blocking backend run in a worker thread (a cancelled call's thread is left to end)."""

    def __init__(self, inner: BlockingRobotBackend) -> None:
        self.inner, self.robot, self.expected = inner, inner.robot, inner.expected
        self.capacity, self.places = inner.capacity, inner.places

    def whereabouts(self) -> Whereabouts:
        return self.inner.whereabouts()

    def progress(self) -> Progress:
        return self.inner.progress()

    async def setup(self) -> None:
        await in_daemon_thread(self.inner.setup)

    async def execute(self, call: SkillCall) -> Outcome:
        return await asyncio.to_thread(self.inner.execute, call)

    async def close(self) -> None:
        await asyncio.to_thread(self.inner.close)


AnyBackend = RobotBackend | BlockingRobotBackend


async def in_daemon_thread(work: Callable[[], None]) -> None:
    """``work()`` in a daemon thread: one that never returns (a robot that never answers its
    setup) cannot keep the process alive after the caller gave up on it."""
    loop = asyncio.get_running_loop()
    done: asyncio.Future[None] = loop.create_future()

    def settle(err: BaseException | None) -> None:
        if not done.done():
            done.set_exception(err) if err is not None else done.set_result(None)

    def run() -> None:
        err: BaseException | None = None
        try:
            work()
        except BaseException as raised:  # handed to the awaiting task, whatever it is
            err = raised
        with contextlib.suppress(RuntimeError):  # the loop closed: nobody waits any more
            loop.call_soon_threadsafe(settle, err)

    threading.Thread(target=run, name="onsite-backend-setup", daemon=True).start()
    await done


def as_async(backend: AnyBackend) -> RobotBackend:
    """The backend itself if it is async, else the blocking one run in a thread."""
    if isinstance(backend, RobotBackend):
        return backend
    if isinstance(backend, BlockingRobotBackend):
        return ThreadedBackend(backend)
    raise TypeError(f"{backend!r} is not a RobotBackend or BlockingRobotBackend")
