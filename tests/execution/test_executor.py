"""The closed-loop parallel executor: simulated and wall clocks, deadlines, hand-over."""

from __future__ import annotations

import asyncio
import itertools
import threading
import time
from collections.abc import Sequence
from pathlib import Path

from helpers import tiny_knowledge, tiny_scenario
from onsite.context import planning_view
from onsite.core.skills import Outcome, Skill, SkillCall
from onsite.execution.backend import BlockingRobotBackend, RobotBackend
from onsite.execution.clock import WallClock
from onsite.execution.executor import Executor
from onsite.planning.sequence.grounded import GroundedSequencer, SubtaskStatus
from onsite.planning.types import Subtask, make_subtasks
from onsite.sim.faults import parse_fault
from onsite.sim.household import SimulatedHousehold, SimulatedRobot

SEQ = dict[str, GroundedSequencer]


def _setup(tmp_path: Path, faults: Sequence[str] = (),
           **sim: object) -> tuple[SimulatedHousehold, SEQ, Executor]:
    sc = tiny_scenario(tmp_path, **sim)
    ctx = planning_view(sc.site, tiny_knowledge())
    world = SimulatedHousehold(sc, seed=0, faults=[parse_fault(f, list(sc.robots)) for f in faults])
    seqs = {r: GroundedSequencer(v) for r, v in ctx.robots.items()}
    executor = Executor(world.backends(), {r: v.skills for r, v in ctx.robots.items()})
    return world, seqs, executor


def test_simulated_makespan_is_the_longest_robot(tmp_path: Path) -> None:
    world, seqs, ex = _setup(tmp_path)
    apple, sponge = make_subtasks(["apple", "sponge"])
    seqs["r1"].add(apple)
    seqs["r2"].add(sponge)
    trace = ex.run(seqs)
    busy = sum(t.busy for t in trace.robots.values())
    assert sorted(world.delivered) == ["apple", "sponge"]
    assert 0 < trace.makespan < busy
    assert trace.makespan == max(t.busy for t in trace.robots.values())


def test_object_not_where_knowledge_says(tmp_path: Path) -> None:
    world, seqs, ex = _setup(tmp_path)
    seqs["r2"].add(make_subtasks(["cup"])[0])  # knowledge says bathroom; it is in the bedroom
    trace = ex.run(seqs)
    args = [(s.skill, s.argument, s.outcome.value) for s in trace.robots["r2"].steps]
    assert args[0] == ("navigation", "b_bath", "succeeded")
    assert ("object_detection", "cup", "failed") in args
    assert ("navigation", "b_bed", "succeeded") in args
    assert world.delivered == ["cup"]


def test_retries_after_failures(tmp_path: Path) -> None:
    _world, seqs, ex = _setup(tmp_path, failure={"pick": 0.6})
    seqs["r1"].add(make_subtasks(["apple"])[0])
    steps = ex.run(seqs).robots["r1"].steps
    picks = [s for s in steps if s.skill == "pick"]
    assert len(picks) > 1 and picks[0].outcome.value == "failed"


def test_unreachable_room_then_next_place(tmp_path: Path) -> None:
    _world, seqs, ex = _setup(tmp_path, faults=["r2:block:b_bath"])
    seqs["r2"].add(make_subtasks(["sponge"])[0])
    trace = ex.run(seqs)
    steps = trace.robots["r2"].steps
    assert [s.reason for s in steps[:3]] == ["unreachable: path to b_bath is blocked"] * 3
    assert (steps[3].skill, steps[3].argument) == ("navigation", "b_hall")  # tie: nearest
    res = seqs["r2"].results()[0]
    assert res.status is SubtaskStatus.FAILED and "b_bath" not in res.places_tried


def test_halted_robot_hands_over_unfinished_subtasks(tmp_path: Path) -> None:
    world, seqs, ex = _setup(tmp_path, faults=["r1:halt-at-step:1"])
    apple, sponge = make_subtasks(["apple", "sponge"])
    seqs["r1"].add(apple)
    seqs["r1"].add(sponge)

    def reallocate(robot: str, left: list[Subtask]) -> dict[str, list[Subtask]]:
        return {"r2": left}

    trace = ex.run(seqs, reallocate)
    assert trace.robots["r1"].halted
    assert [r.object for r in trace.reallocations] == ["apple", "sponge"]
    assert "sponge" in world.delivered and "apple" not in world.delivered


class SpyBackend(RobotBackend):
    """Records every call it receives and answers from the simulated robot it wraps."""

    def __init__(self, inner: SimulatedRobot) -> None:
        self.inner, self.robot = inner, inner.robot
        self.calls: list[SkillCall] = []

    async def execute(self, call: SkillCall) -> Outcome:
        self.calls.append(call)
        return self.inner.act(call)


class SleepyBackend(BlockingRobotBackend):
    """A blocking robot: each skill takes ``scale`` wall seconds per simulated second."""

    def __init__(self, inner: SimulatedRobot, scale: float, log: list[tuple[str, float, float]]):
        self.inner, self.robot, self.scale, self.log = inner, inner.robot, scale, log

    def execute(self, call: SkillCall) -> Outcome:
        start = time.monotonic()
        out = self.inner.act(call)
        time.sleep(out.duration * self.scale)
        self.log.append((self.robot, start, time.monotonic()))
        return out


class HangingBackend(RobotBackend):
    """A robot that never answers its first call (SIGSTOP-like); counts cancellations."""

    def __init__(self, robot: str) -> None:
        self.robot, self.cancelled = robot, 0

    async def execute(self, call: SkillCall) -> Outcome:
        await asyncio.Event().wait()
        raise AssertionError("unreachable")

    async def cancel(self) -> None:
        self.cancelled += 1


class CrashingBackend(RobotBackend):
    def __init__(self, robot: str) -> None:
        self.robot = robot

    async def execute(self, call: SkillCall) -> Outcome:
        raise ConnectionError("robot unplugged")


def _two_subtasks(seqs: SEQ) -> None:
    apple, sponge = make_subtasks(["apple", "sponge"])
    seqs["r1"].add(apple)
    seqs["r2"].add(sponge)


def test_call_outside_the_skill_set_never_reaches_the_backend(tmp_path: Path) -> None:
    world, seqs, _ = _setup(tmp_path)
    spies = {r: SpyBackend(world.robot(r)) for r in seqs}
    ex = Executor(spies, {"r1": frozenset({Skill.NAVIGATION}), "r2": frozenset(Skill)})
    _two_subtasks(seqs)
    trace = ex.run(seqs)
    assert all(c.skill is Skill.NAVIGATION for c in spies["r1"].calls)
    refused = [s for s in trace.robots["r1"].steps if s.skill is Skill.OBJECT_DETECTION]
    assert refused and all("not a skill of r1" in (s.reason or "") for s in refused)
    assert {c.skill for c in spies["r2"].calls} == set(Skill)


class MeetingBackend(SleepyBackend):
    """A blocking robot whose first call waits for the other robot's first call to start: it
    can end only if the executor runs the two robots' calls at once."""

    def __init__(self, inner: SimulatedRobot, meeting: threading.Barrier,
                 log: list[tuple[str, float, float]]) -> None:
        super().__init__(inner, 0.001, log)
        self.meeting, self.met = meeting, False

    def execute(self, call: SkillCall) -> Outcome:
        if not self.met:
            self.met = True
            self.meeting.wait(timeout=30)  # BrokenBarrierError if the calls never overlap
        return super().execute(call)


def test_blocking_backends_overlap_in_wall_time(tmp_path: Path) -> None:
    """Two blocking robots on the wall clock run at once: each one's first call is in progress
    while the other's starts (a rendezvous, not a timing)."""
    world, seqs, _ = _setup(tmp_path)
    log: list[tuple[str, float, float]] = []
    meeting = threading.Barrier(2)
    backends = {r: MeetingBackend(world.robot(r), meeting, log) for r in seqs}
    ex = Executor(backends, {r: frozenset(Skill) for r in seqs}, clock=WallClock())
    _two_subtasks(seqs)
    trace = ex.run(seqs)
    assert trace.clock == "wall" and sorted(world.delivered) == ["apple", "sponge"]
    assert not meeting.broken and all(b.met for b in backends.values())
    assert all(s.end >= s.start for t in trace.robots.values() for s in t.steps)


def test_wall_timestamps_come_from_the_clock_not_the_backend(tmp_path: Path) -> None:
    """A backend that reports no duration still gets real, increasing timestamps."""

    class NoDuration(SleepyBackend):
        def execute(self, call: SkillCall) -> Outcome:
            out = super().execute(call)
            return out.model_copy(update={"duration": 0.0})

    world, seqs, _ = _setup(tmp_path)
    log: list[tuple[str, float, float]] = []
    backends = {r: NoDuration(world.robot(r), 0.001, log) for r in seqs}
    _two_subtasks(seqs)
    trace = Executor(backends, {r: frozenset(Skill) for r in seqs}, clock=WallClock()).run(seqs)
    assert trace.makespan > 0
    steps = trace.robots["r1"].steps
    assert all(a.end <= b.start for a, b in itertools.pairwise(steps))


def test_a_hanging_robot_is_cut_off_at_its_deadline_and_its_work_moves(tmp_path: Path) -> None:
    world, seqs, _ = _setup(tmp_path)
    hang = HangingBackend("r1")
    ex = Executor({"r1": hang, "r2": world.robot("r2")}, {r: frozenset(Skill) for r in seqs},
                  deadline=0.05)
    seqs["r1"].add(make_subtasks(["apple"])[0])
    trace = ex.run(seqs, lambda robot, left: {"r2": left})
    assert trace.robots["r1"].halted and hang.cancelled == 1
    assert "no answer within 0.05 s" in (trace.robots["r1"].halt_reason or "")
    assert [m.to for m in trace.reallocations] == ["r2"]
    assert not world.delivered  # the apple is in r1's zone: r2 searches in vain, but it tried
    assert trace.robots["r2"].steps


def test_a_crashing_backend_halts_its_robot_not_the_team(tmp_path: Path) -> None:
    world, seqs, _ = _setup(tmp_path)
    ex = Executor({"r1": CrashingBackend("r1"), "r2": world.robot("r2")},
                  {r: frozenset(Skill) for r in seqs})
    _two_subtasks(seqs)
    trace = ex.run(seqs)
    assert trace.robots["r1"].halted and "robot unplugged" in (trace.robots["r1"].halt_reason or "")
    assert world.delivered == ["sponge"]


def test_blocking_backend_runs_off_the_event_loop_thread(tmp_path: Path) -> None:
    world, seqs, _ = _setup(tmp_path)
    threads: set[int] = set()

    class Where(SleepyBackend):
        def execute(self, call: SkillCall) -> Outcome:
            threads.add(threading.get_ident())
            return super().execute(call)

    backends = {r: Where(world.robot(r), 0.0, []) for r in seqs}
    _two_subtasks(seqs)
    Executor(backends, {r: frozenset(Skill) for r in seqs}).run(seqs)
    assert threads and threading.get_ident() not in threads


def test_a_slow_sequencer_does_not_stall_the_other_robots(tmp_path: Path) -> None:
    """In real time, a sequencer thinking for a while (a language model) runs off the loop."""
    world, seqs, _ = _setup(tmp_path)

    class Thinking(GroundedSequencer):
        def next_call(self) -> SkillCall | None:
            time.sleep(0.3)
            return super().next_call()

    seqs["r1"] = Thinking(seqs["r1"].view)
    _two_subtasks(seqs)
    log: list[tuple[str, float, float]] = []
    backends = {r: SleepyBackend(world.robot(r), 0.0005, log) for r in seqs}
    trace = Executor(backends, {r: frozenset(Skill) for r in seqs}, clock=WallClock()).run(seqs)
    first_r1 = trace.robots["r1"].steps[0].start
    assert any(s.end <= first_r1 for s in trace.robots["r2"].steps)
