"""Following a run step by step: what goes live adds up to the recording, never ahead of a robot."""

from __future__ import annotations

import math
from typing import Any

import foxglove
import pytest

from onsite.core.skills import Skill
from onsite.execution.clock import WallClock
from onsite.execution.executor import RunObserver
from onsite.execution.trace import Reallocation, Step, StepStart
from onsite.knowledge import KnowledgeSet
from onsite.knowledge_sets import paper_tables
from onsite.pipeline import Plan, RunResult, run_instruction
from onsite.planning.planners.registry import make_planner
from onsite.planning.types import Decomposition
from onsite.runs import Robots, RunHooks
from onsite.scenario import Scenario
from onsite.sim.household import SimulatedHousehold
from onsite.viz import build_replay
from onsite.viz.channels import ChannelMessage, timed_messages
from onsite.viz.follow import LiveRun
from onsite.viz.motion import position
from onsite.viz.record import Channels
from onsite.viz.watch import FleetWatch
from viz.conftest import APPLE_AND_BANANA
from viz.mcap_read import protobuf_decoder

ORIGIN = 1_000.0
Key = tuple[str, str, float]


class Tapped(Channels):
    """Channels that keep what was logged, in order."""

    def __init__(self) -> None:
        super().__init__(foxglove.Context())
        self.logged: list[ChannelMessage] = []

    def log(self, m: ChannelMessage) -> None:
        super().log(m)
        self.logged.append(m)


def _events(run: RunResult) -> list[tuple[str, Step | Reallocation]]:
    """The run's steps and reallocations in the order a real-time executor reports them."""
    events: list[tuple[float, str, Step | Reallocation]] = [
        (s.end, r, s) for r, t in run.robots.items() for s in t.steps]
    events += [(m.time + 1e-9, m.from_robot, m) for m in run.reallocations]
    return [(r, e) for _, r, e in sorted(events, key=lambda x: x[0])]


def _follow(run: RunResult, house: Scenario, tables: KnowledgeSet,
            check: Any = None) -> tuple[Tapped, LiveRun]:
    channels = Tapped()
    live = LiveRun(channels, house.site, tables, clock=lambda: ORIGIN)
    decomposition = Decomposition(subtasks=run.subtasks, status=run.status)
    live.planned(run.instruction, run.planner, decomposition, run.initial_allocation or run.allocation)
    for robot, event in _events(run):
        live(robot, event)
        if check is not None:
            check(live, channels)
    live.finish(run)
    return channels, live


def _timed(messages: list[ChannelMessage]) -> list[Key]:
    shown = {"/tf", "/carrying", "/log", "/allocation"}
    return sorted((m.topic, m.robot or "", round(m.time, 6)) for m in messages if m.topic in shown)


@pytest.mark.parametrize("which", ["run", "halted_run"])
def test_everything_sent_live_adds_up_to_the_recording(which: str, request: pytest.FixtureRequest,
                                                       house: Scenario, tables: KnowledgeSet) -> None:
    run: RunResult = request.getfixturevalue(which)
    channels, _ = _follow(run, house, tables)
    recording = timed_messages(build_replay(run, house.site, tables), ORIGIN)
    assert _timed(channels.logged) == _timed(recording)  # nothing lost, nothing twice


def test_nothing_about_a_robot_is_sent_beyond_its_last_finished_step(
        halted_run: RunResult, house: Scenario, tables: KnowledgeSet) -> None:
    seen: list[int] = []

    def check(live: LiveRun, channels: Tapped) -> None:
        for m in channels.logged[seen[-1] if seen else 0:]:
            if m.robot is not None and m.topic != "/run":
                assert m.time <= ORIGIN + live.traces[m.robot].end + 1e-6, m
        seen.append(len(channels.logged))

    channels, _ = _follow(halted_run, house, tables, check)
    runs = [m.message["state"] for m in channels.logged if m.topic == "/run"]
    assert runs == ["running", "finished"]
    halts = [m for m in channels.logged if m.topic == "/log" and "out of service" in repr(m.message)]
    finished = next(i for i, m in enumerate(channels.logged) if m.topic == "/run" and
                    m.message["state"] == "finished")
    # a halt is known from the result only: it comes once the run has finished
    assert halts and all(channels.logged.index(h) > finished for h in halts)


def test_the_executor_tells_the_observer_each_step_in_order(house: Scenario, tables: KnowledgeSet) -> None:
    told: list[tuple[str, Step | Reallocation]] = []
    world = SimulatedHousehold(house, seed=0)
    run = run_instruction("Could you please find an apple and a banana?", house.site, paper_tables(),
                          make_planner("grounded"), world.backends(),
                          hooks=RunHooks(observer=lambda r, e: told.append((r, e))))
    for robot, trace in run.robots.items():
        assert [e for r, e in told if r == robot and isinstance(e, Step)] == trace.steps


def test_a_failing_observer_does_not_stop_the_run(house: Scenario, tables: KnowledgeSet) -> None:
    def broken(robot: str, event: Step | Reallocation) -> None:
        raise RuntimeError("viewer crashed")

    run = run_instruction("Could you please find an apple and a banana?", house.site, tables,
                          make_planner("grounded"), SimulatedHousehold(house).backends(),
                          hooks=RunHooks(observer=broken))
    assert run.success


def test_the_plan_hook_tells_the_first_allocation_once(house: Scenario, tables: KnowledgeSet) -> None:
    plans: list[Plan] = []
    run = run_instruction("Could you please find an apple and a banana?", house.site, tables,
                          make_planner("grounded"), SimulatedHousehold(house).backends(),
                          hooks=RunHooks(plan=plans.append))
    assert [(p.instruction, p.planner, [s.object for s in p.decomposition.subtasks]) for p in plans] \
        == [(run.instruction, "grounded", ["apple", "banana"])]
    assert plans[0].allocation == run.initial_allocation and run.initial_allocation


def test_the_plan_hook_tells_a_plan_with_nothing_allocated(house: Scenario,
                                                          tables: KnowledgeSet) -> None:
    plans: list[Plan] = []
    run = run_instruction("Bring me a unicorn.", house.site, tables, make_planner("grounded"),
                          SimulatedHousehold(house).backends(), hooks=RunHooks(plan=plans.append))
    assert not run.subtasks and [(p.decomposition.subtasks, p.allocation) for p in plans] == [([], {})]


def test_without_a_server_the_watch_only_keeps_what_the_robots_reported(house: Scenario,
                                                                         tables: KnowledgeSet) -> None:
    watch = FleetWatch()
    assert watch(Robots(house.site, tables, {})) is None
    assert watch.site is house.site and watch.knowledge is tables


class Clock:
    """The live view's clock, set by the test to the run's own time."""

    def __init__(self) -> None:
        self.t = ORIGIN

    def __call__(self) -> float:
        return self.t


def _follow_moving(run: RunResult, house: Scenario, tables: KnowledgeSet) -> tuple[Tapped, LiveRun,
                                                                                  dict[str, list[Any]]]:
    """Follow a run told each step's start and end at its time, moving every 0.25 s between;
    also returns, per robot, the last pose sent just before each of its steps ended."""
    channels, clock = Tapped(), Clock()
    live = LiveRun(channels, house.site, tables, clock=clock)
    live.planned(run.instruction, run.planner, Decomposition(subtasks=run.subtasks, status=run.status),
                 run.initial_allocation or run.allocation)
    timeline: list[tuple[float, int, str, Any]] = [
        (s.start, 1, r, StepStart(step=s.step, skill=s.skill, argument=s.argument, start=s.start))
        for r, t in run.robots.items() for s in t.steps]
    timeline += [(s.end, 0, r, s) for r, t in run.robots.items() for s in t.steps]
    timeline += [(i * 0.25, 2, "", None) for i in range(int(run.makespan / 0.25) + 1)]
    before_end: dict[str, list[Any]] = {r: [] for r in run.robots}
    for at, _, robot, event in sorted(timeline, key=lambda e: (e[0], e[1])):
        clock.t = ORIGIN + at
        if isinstance(event, StepStart):
            live.step_started(robot, event)
        elif isinstance(event, Step):
            before_end[robot].append(_last_pose(channels, robot))
            live(robot, event)
        else:
            live.move()
    live.finish(run)
    return channels, live, before_end


def _last_pose(channels: Tapped, robot: str) -> ChannelMessage | None:
    return next((m for m in reversed(channels.logged) if m.topic == "/tf" and m.robot == robot), None)


def _xy(m: ChannelMessage) -> tuple[float, float]:
    """Where a logged ``/tf`` message puts its robot (decoded as a client would)."""
    schema = m.message.get_schema()
    tf = protobuf_decoder(schema.data, schema.name)(m.message.encode())
    return tf.translation.x, tf.translation.y


def test_a_navigating_robot_moves_live_before_its_step_ends(run: RunResult, house: Scenario,
                                                            tables: KnowledgeSet) -> None:
    channels, live, before_end = _follow_moving(run, house, tables)
    replay = build_replay(run, house.site, tables)
    moved = 0
    for robot, trace in run.robots.items():
        frames = replay.tracks[robot]
        for s, last in zip(trace.steps, before_end[robot], strict=True):
            start, end = position(frames, s.start), position(frames, s.end)
            if s.skill is not Skill.NAVIGATION or math.dist(start, end) < 1.0 or s.end - s.start < 1:
                continue
            # before the step said how it went, the robot was on its way, nearer the target
            assert last is not None and ORIGIN + s.start < last.time < ORIGIN + s.end
            here = _xy(last)
            assert math.dist(here, end) < math.dist(start, end) - 0.1, (robot, s.step)
            moved += 1
        tfs = [m for m in channels.logged if m.topic == "/tf" and m.robot == robot]
        assert [m.time for m in tfs] == sorted({m.time for m in tfs})  # in time order, none twice
        for s in trace.steps:  # once a step has ended, the robot stands where it really is
            after = [m for m in tfs if m.time >= ORIGIN + s.end]
            assert _xy(after[0]) == pytest.approx(position(frames, s.end))
    assert moved >= 2
    assert all(p.ratio > 0 for p in live.paces.values())


def test_motion_ahead_leaves_every_other_message_as_recorded(run: RunResult, house: Scenario,
                                                            tables: KnowledgeSet) -> None:
    channels, _, _ = _follow_moving(run, house, tables)
    recording = timed_messages(build_replay(run, house.site, tables), ORIGIN)
    others = [m for m in channels.logged if m.topic != "/tf"]
    assert _timed(others) == [k for k in _timed(recording) if k[0] != "/tf"]


class Told(RunObserver):
    """Keeps what the executor tells: each start and each end, in order."""

    def __init__(self) -> None:
        self.told: list[tuple[str, StepStart | Step | Reallocation | float]] = []

    def __call__(self, robot: str, event: Step | Reallocation) -> None:
        self.told.append((robot, event))

    def step_started(self, robot: str, start: StepStart) -> None:
        self.told.append((robot, start))


def test_the_executor_tells_each_step_start_before_its_end(house: Scenario, tables: KnowledgeSet) -> None:
    observer = Told()
    run = run_instruction(APPLE_AND_BANANA, house.site, tables, make_planner("grounded"),
                          SimulatedHousehold(house).backends(), hooks=RunHooks(observer=observer))
    for robot, trace in run.robots.items():
        mine = [e for r, e in observer.told if r == robot and not isinstance(e, Reallocation)]
        expected: list[StepStart | Step] = []
        for s in trace.steps:
            expected += [StepStart(step=s.step, skill=s.skill, argument=s.argument, start=s.start), s]
        assert mine == expected


def _first_drive(run: RunResult, house: Scenario, tables: KnowledgeSet) -> tuple[str, Step]:
    """A robot and its first navigation step that really moves it."""
    replay = build_replay(run, house.site, tables)
    for robot, trace in run.robots.items():
        for s in trace.steps:
            frames = replay.tracks[robot]
            if s.skill is Skill.NAVIGATION and math.dist(position(frames, s.start),
                                                         position(frames, s.end)) > 1.0:
                return robot, s
    raise AssertionError("no navigation moves a robot")


def test_a_call_that_ends_after_its_robot_was_shown_there_snaps_to_its_true_end(
        run: RunResult, house: Scenario, tables: KnowledgeSet) -> None:
    robot, s = _first_drive(run, house, tables)
    channels, clock = Tapped(), Clock()
    live = LiveRun(channels, house.site, tables, clock=clock)
    live.planned(run.instruction, run.planner, Decomposition(subtasks=run.subtasks, status=run.status),
                 run.initial_allocation or run.allocation)
    for earlier in run.robots[robot].steps[: s.step - 1]:
        live(robot, earlier)
    live.step_started(robot, StepStart(step=s.step, skill=s.skill, argument=s.argument, start=s.start))
    clock.t = ORIGIN + s.end + 0.5  # the answer comes late: the view has shown the robot already
    live.move()
    shown = _last_pose(channels, robot)
    live(robot, s)
    last = _last_pose(channels, robot)
    assert shown is not None and last is not None and last.time > shown.time
    frames = build_replay(run, house.site, tables).tracks[robot]
    assert _xy(last) == pytest.approx(position(frames, s.end))


def test_an_observer_failing_on_a_start_does_not_stop_the_run(house: Scenario,
                                                             tables: KnowledgeSet) -> None:
    class Broken(Told):
        def step_started(self, robot: str, start: StepStart) -> None:
            raise RuntimeError("viewer crashed")

    observer = Broken()
    run = run_instruction(APPLE_AND_BANANA, house.site, tables, make_planner("grounded"),
                          SimulatedHousehold(house).backends(), hooks=RunHooks(observer=observer))
    assert run.success  # and every end was still told
    assert len([e for _, e in observer.told if isinstance(e, Step)]) == \
        sum(len(t.steps) for t in run.robots.values())


def test_a_fleet_robots_first_drive_is_drawn_at_its_time_scale(house: Scenario,
                                                                tables: KnowledgeSet) -> None:
    """Before any call has ended, a navigation is expected to take its nominal seconds times the
    robot's time scale (what the fleet's robots report), not its nominal seconds."""
    live = LiveRun(Tapped(), house.site, tables, clock=Clock())
    live.time_scales({"robot1": 0.1, "robot2": float("nan"), "ghost": 0.5})
    first = StepStart(step=1, skill=Skill.NAVIGATION, argument="kitchen", start=0.0)
    for robot in ("robot1", "robot2"):
        live.step_started(robot, first)
    one, two = live.underway["robot1"], live.underway["robot2"]
    assert one.frames is not None and two.frames is not None and one.nominal > 0
    assert one.frames[-1].t == pytest.approx(one.nominal * 0.1)  # robot1's own scale
    assert two.frames[-1].t == pytest.approx(two.nominal)  # a bad scale is ignored: nominal pace
    assert "ghost" not in live.paces


def test_a_wall_clock_run_tells_when_its_clock_started_before_any_step(
        house: Scenario, tables: KnowledgeSet) -> None:
    class Started(Told):
        def run_started(self, started_at: float) -> None:
            self.told.append(("", started_at))

    wall, simulated = Started(), Started()
    run = run_instruction(APPLE_AND_BANANA, house.site, tables, make_planner("grounded"),
                          SimulatedHousehold(house).backends(), hooks=RunHooks(observer=wall),
                          clock=WallClock())
    first = wall.told[0][1]
    assert first == run.started_at
    assert sum(1 for r, _ in wall.told if r == "") == 1
    run_instruction(APPLE_AND_BANANA, house.site, tables, make_planner("grounded"),
                    SimulatedHousehold(house).backends(), hooks=RunHooks(observer=simulated))
    assert all(r != "" for r, _ in simulated.told)  # simulated time has no wall-clock start
    live = LiveRun(Tapped(), house.site, tables, clock=Clock())
    live.run_started(ORIGIN + 0.25)
    assert live.origin == ORIGIN + 0.25  # the run's times count from the executor's start
