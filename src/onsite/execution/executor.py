"""The closed-loop parallel executor: the only place that loops over time.

Every robot runs its own loop as an asyncio task: ask its sequencer for the next skill call,
execute it on its backend (within a deadline), feed the outcome back. A clock says what time
is: simulated (virtual time, exact and deterministic) or wall (real time, robots concurrent).
A halted robot's unfinished subtasks are handed to a reallocation callback at run time.
"""

from __future__ import annotations

import asyncio
import logging
from abc import ABC, abstractmethod
from collections.abc import Awaitable, Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any, Protocol

from onsite.core.numbers import MAX_DURATION, MAX_ROBOT_STEPS, MAX_RUN_SECONDS
from onsite.core.skills import Outcome, OutcomeKind, Skill, SkillCall
from onsite.core.tasks import Sequencer, Subtask
from onsite.execution.backend import AnyBackend, RobotBackend, as_async
from onsite.execution.clock import Clock, SimulatedClock
from onsite.execution.stop import Stop
from onsite.execution.trace import Reallocation, RobotTrace, Step, StepStart, Trace, held_after

log = logging.getLogger(__name__)

Reallocate = Callable[[str, list[Subtask]], dict[str, list[Subtask]]]


class Move(Protocol):
    """A subtask moved between robots during the run (see ``Adapter``)."""

    @property
    def subtask(self) -> Subtask: ...
    @property
    def from_robot(self) -> str: ...
    @property
    def to(self) -> str: ...
    @property
    def reason(self) -> str: ...


class Adapter(Protocol):
    """Run-time re-planning: wired to the sequencers, asked when a robot is idle, told of halts;
    the moves it made are drained after every step (traced, receivers woken)."""

    def attach(self, sequencers: Mapping[str, Sequencer]) -> None: ...
    def when_idle(self, robot: str, now: float, free_at: Mapping[str, float]) -> bool: ...
    def robot_halted(self, robot: str) -> None: ...
    def take_moves(self) -> Sequence[Move]: ...

Deadline = float | Callable[[str, SkillCall], float]
DEFAULT_DEADLINE = 120.0
STOP_GRACE = 5.0
LAST_START = MAX_RUN_SECONDS - MAX_DURATION
"""The latest a call may start on a run's clock: one that started later could end past the
clock's limit (a call takes at most ``MAX_DURATION``)."""
"""Seconds a call in flight may take to end after its run was stopped and it was cancelled."""
Observer = Callable[[str, Step | Reallocation], None]
"""Told of each finished step (its robot, the step) and each reallocation (the robot that gave
the subtask up, the move) as it happens; a failing observer is logged and never stops the run."""


class RunObserver(ABC):
    """An observer that may also hear each step start (``step_started``), not only its end: a
    live view moves a robot while it drives. Any other ``Observer`` is told ends only."""

    @abstractmethod
    def __call__(self, robot: str, event: Step | Reallocation) -> None:
        """A robot finished a step, or gave a subtask up (the ``Observer`` call)."""

    def step_started(self, robot: str, start: StepStart) -> None:  # noqa: B027  (optional hook)
        """A robot began a skill call (nothing to do by default)."""

    def run_started(self, started_at: float) -> None:  # noqa: B027  (optional hook)
        """A wall-clock run's clock started, at ``started_at`` epoch seconds: every step's times
        count from it (nothing to do by default)."""

    def time_scales(self, scales: Mapping[str, float]) -> None:  # noqa: B027  (optional hook)
        """Each robot's wall seconds per simulated second, where the run knows them (a fleet's
        simulated robots), before it starts (nothing to do by default)."""


def safely(tell: Callable[[], object], on: str) -> None:
    """Tell an observer something; its failure is logged (``on`` what), never raised into the run."""
    try:
        tell()
    except Exception as err:
        log.warning("run observer failed on %s: %s", on, err)


@dataclass
class _Run:
    """The state of one run: sequencers, traces and when each robot is next free."""

    sequencers: Mapping[str, Sequencer]
    reallocate: Reallocate | None
    trace: Trace
    free_at: dict[str, float] = field(default_factory=dict)
    parked: set[str] = field(default_factory=set)


@dataclass
class Executor:
    """Runs sequencers against backends; ``skills`` limits what each robot may execute.

    ``deadline`` (wall seconds, or a function of robot and call) bounds every call: a call past
    it is cancelled and its robot treated as halted. Once ``stop`` is set no robot starts a
    call, and each call in flight is cancelled (given ``STOP_GRACE`` to end). A robot halts
    before its call past ``max_steps`` (1 to ``MAX_ROBOT_STEPS``), and before a call once its
    clock is past ``LAST_START``, so that every step and time of the trace is within bounds.
    """

    backends: Mapping[str, AnyBackend]
    skills: Mapping[str, frozenset[Skill]]
    clock: Clock = field(default_factory=SimulatedClock)
    deadline: Deadline = DEFAULT_DEADLINE
    max_steps: int = 200
    adapter: Adapter | None = None
    observer: Observer | None = None
    stop: Stop | None = None

    def __post_init__(self) -> None:
        if not 1 <= self.max_steps <= MAX_ROBOT_STEPS:
            raise ValueError(f"max_steps is {self.max_steps}; give 1 to {MAX_ROBOT_STEPS:,}")

    def run(self, sequencers: Mapping[str, Sequencer],
            reallocate: Reallocate | None = None) -> Trace:
        """Execute until every robot is idle or halted; returns the trace."""
        return asyncio.run(self.arun(sequencers, reallocate))

    async def arun(self, sequencers: Mapping[str, Sequencer],
                   reallocate: Reallocate | None = None) -> Trace:
        """The same as ``run``, awaitable from a running event loop."""
        backends = {r: as_async(self.backends[r]) for r in sequencers}
        await asyncio.gather(*(b.setup() for b in backends.values()))
        state = _Run(sequencers, reallocate, Trace(robots={r: RobotTrace() for r in sequencers},
                                                   clock=self.clock.kind))
        self.clock.start(list(sequencers))
        state.trace.started_at = self.clock.started_at()
        if state.trace.started_at is not None:
            self._tell_started(state.trace.started_at)
        if self.adapter is not None:
            self.adapter.attach(sequencers)
        try:
            await asyncio.gather(*(self._loop(r, backends[r], state) for r in sequencers))
        finally:
            await asyncio.gather(*(b.close() for b in backends.values()), return_exceptions=True)
        return state.trace

    async def _loop(self, robot: str, backend: RobotBackend, state: _Run) -> None:
        """One robot: next call, execute, observe, until idle for good or halted."""
        sequencer, steps = state.sequencers[robot], state.trace.robots[robot].steps
        at: float | None = 0.0
        while await self.clock.turn(robot, at):
            state.parked.discard(robot)
            if self._stopped():
                break
            call = await self._next_call(sequencer)
            if call is None or len(steps) >= self.max_steps or self.clock.now() > LAST_START:
                if call is not None:
                    self._halt(robot, state, _limit_reached(len(steps) >= self.max_steps))
                    break
                if self._took_work(robot, state):
                    at = self.clock.now()
                    continue
                state.parked.add(robot)
                at = None
                continue
            start = self.clock.now()
            self._tell_start(robot, StepStart(step=len(steps) + 1, skill=call.skill,
                                              argument=call.argument, start=round(start, 2)))
            outcome = await self._execute(robot, backend, call)
            end = self.clock.end_of(start, outcome)
            steps.append(_step(len(steps) + 1, call, outcome, start, end, held_after(steps)))
            self._observe(robot, steps[-1])
            sequencer.observe(call, outcome)
            state.free_at[robot] = end
            self._apply_moves(end, state)
            if outcome.halted:
                self._halt(robot, state, outcome.reason)
                self._hand_over(robot, end, state)
                break
            at = end
        self.clock.finish(robot)

    async def _next_call(self, sequencer: Sequencer) -> SkillCall | None:
        """The sequencer's next call; in real time off the event loop, so that a sequencer that
        asks a language model (the paper's dialogue) does not stall the other robots; one that
        says it never blocks (``blocking = False``) on the loop, without a thread hand-off."""
        if isinstance(self.clock, SimulatedClock) or not sequencer.blocking:
            return sequencer.next_call()
        return await asyncio.to_thread(sequencer.next_call)

    def _stopped(self) -> bool:
        return self.stop is not None and self.stop.is_set()

    async def _execute(self, robot: str, backend: RobotBackend, call: SkillCall) -> Outcome:
        """Validate the call against the robot's skills, then run it within its deadline."""
        if call.skill not in self.skills[robot]:
            return Outcome.failure(f"{call.skill.value} is not a skill of {robot}",
                                   kind=OutcomeKind.REFUSED)
        limit = self.deadline(robot, call) if callable(self.deadline) else self.deadline
        try:
            return await asyncio.wait_for(self._unless_stopped(backend, call), timeout=limit)
        except TimeoutError:
            await _quietly(backend.cancel())
            return Outcome.failure(f"no answer within {limit:g} s: robot treated as halted",
                                   halted=True, kind=OutcomeKind.TIMED_OUT)
        except Exception as err:  # a backend that crashes halts its robot, not the team
            # A call that fails as its run is being stopped (a journal that cannot be written,
            # a signal) is the stop's to report, in its own line: no warning of a backend fault.
            (log.info if self._stopped() else log.warning)("%s: backend failed on %s: %s",
                                                            robot, call, err)
            return Outcome.failure(f"backend error: {err}", halted=True,
                                   kind=OutcomeKind.BACKEND_ERROR)

    async def _unless_stopped(self, backend: RobotBackend, call: SkillCall) -> Outcome:
        """The call's outcome; if the run stops meanwhile, the call is cancelled and its robot
        ends its run here (halted, the outcome kept: a pick that succeeded still holds)."""
        task: asyncio.Future[Outcome] = asyncio.ensure_future(backend.execute(call))
        if self.stop is None:
            return await task
        either: list[asyncio.Future[Any]] = [task, self.stop.future]
        try:
            await asyncio.wait(either, return_when=asyncio.FIRST_COMPLETED)
        except asyncio.CancelledError:  # the call's deadline passed
            task.cancel()
            raise
        if not task.done():
            await _quietly(backend.cancel())
            await asyncio.wait([task], timeout=STOP_GRACE)
        if not task.done():
            task.cancel()
            return Outcome.failure("run interrupted: the call was cancelled and did not end within "
                                   f"{STOP_GRACE:g} s", halted=True, kind=OutcomeKind.INTERRUPTED)
        outcome = task.result()
        if self.stop.is_set() and not outcome.halted:
            return outcome.model_copy(update={"halted": True,
                                              "reason": outcome.reason or "run interrupted"})
        return outcome

    def _took_work(self, robot: str, state: _Run) -> bool:
        """Ask the adapter for work for an idle robot; apply what moved."""
        if self.adapter is None:
            return False
        took = self.adapter.when_idle(robot, self.clock.now(), state.free_at)
        self._apply_moves(self.clock.now(), state)
        return took

    def _apply_moves(self, when: float, state: _Run) -> None:
        """Trace the adapter's moves and wake idle receivers."""
        if self.adapter is None:
            return
        for m in self.adapter.take_moves():
            state.trace.reallocations.append(Reallocation(
                subtask=m.subtask.id, object=m.subtask.object, from_robot=m.from_robot, to=m.to,
                time=round(when, 2), reason=m.reason))
            self._observe(m.from_robot, state.trace.reallocations[-1])
            if m.to in state.parked:
                self.clock.wake(m.to, max(state.free_at.get(m.to, 0.0), when))

    def _observe(self, robot: str, event: Step | Reallocation) -> None:
        """Tell the observer, if any, that a step ended or a subtask moved."""
        if (observer := self.observer) is not None:
            safely(lambda: observer(robot, event), robot)

    def _tell_started(self, started_at: float) -> None:
        """Tell a ``RunObserver`` when the run's wall clock started."""
        if isinstance(observer := self.observer, RunObserver):
            safely(lambda: observer.run_started(started_at), "the run's start")

    def _tell_start(self, robot: str, start: StepStart) -> None:
        """Tell a ``RunObserver`` that a step began."""
        if isinstance(observer := self.observer, RunObserver):
            safely(lambda: observer.step_started(robot, start), f"{robot}'s step start")

    def _halt(self, robot: str, state: _Run, reason: str | None) -> None:
        trace = state.trace.robots[robot]
        trace.halted, trace.halt_reason = True, reason
        log.info("%s halted: %s", robot, reason)
        if self.adapter is not None:
            self.adapter.robot_halted(robot)

    def _hand_over(self, robot: str, when: float, state: _Run) -> None:
        """Give a halted robot's unfinished subtasks to others, waking idle receivers."""
        left = state.sequencers[robot].drop_unfinished()
        if not left or state.reallocate is None:
            return
        plan = state.reallocate(robot, left)
        for other, subtasks in plan.items():
            for st in subtasks:
                state.sequencers[other].add(st)
                state.trace.reallocations.append(Reallocation(
                    subtask=st.id, object=st.object, from_robot=robot, to=other,
                    time=round(when, 2), reason=state.trace.robots[robot].halt_reason or ""))
                self._observe(robot, state.trace.reallocations[-1])
            if subtasks and other in state.parked:
                self.clock.wake(other, max(state.free_at.get(other, 0.0), when))


def _limit_reached(steps: bool) -> str:
    """Why a robot with a call to make halts: its step limit, or its run's clock limit."""
    if steps:
        return "step limit reached"
    return (f"the run's clock limit reached: no call starts after {LAST_START:.6g} s, a day "
            f"before the limit of {MAX_RUN_SECONDS:.0e} s")


def _step(n: int, call: SkillCall, outcome: Outcome, start: float, end: float,
          held: list[str]) -> Step:
    """The step record; a successful place lists what it put down (the first object held)."""
    placed = held[:1] if call.skill is Skill.PLACE and outcome.ok else []
    return Step(step=n, skill=call.skill, argument=call.argument, outcome=outcome.status,
                reason=outcome.reason, start=round(start, 2), end=round(end, 2), placed=placed)


async def _quietly(awaitable: Awaitable[None]) -> None:
    """Await a cleanup call; its failure must not mask the outcome being reported."""
    try:
        await awaitable
    except Exception as err:
        log.warning("cleanup failed: %s", err)
