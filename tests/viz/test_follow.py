"""Following a run step by step: what goes live adds up to the recording, never ahead of a robot."""

from __future__ import annotations

from typing import Any

import foxglove
import pytest

from onsite.execution.trace import Reallocation, Step
from onsite.knowledge import KnowledgeSet
from onsite.knowledge_sets import paper_tables
from onsite.pipeline import Plan, RunResult, run_instruction
from onsite.planning.planners.registry import make_planner
from onsite.planning.types import Decomposition
from onsite.scenario import Scenario
from onsite.sim.household import SimulatedHousehold
from onsite.viz import build_replay
from onsite.viz.channels import ChannelMessage, timed_messages
from onsite.viz.follow import LiveRun
from onsite.viz.record import Channels
from onsite.viz.watch import FleetWatch, PlanTap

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
                          observer=lambda r, e: told.append((r, e)))
    for robot, trace in run.robots.items():
        assert [e for r, e in told if r == robot and isinstance(e, Step)] == trace.steps


def test_a_failing_observer_does_not_stop_the_run(house: Scenario, tables: KnowledgeSet) -> None:
    def broken(robot: str, event: Step | Reallocation) -> None:
        raise RuntimeError("viewer crashed")

    run = run_instruction("Could you please find an apple and a banana?", house.site, tables,
                          make_planner("grounded"), SimulatedHousehold(house).backends(), observer=broken)
    assert run.success


def test_the_plan_tap_tells_the_first_allocation_once(house: Scenario, tables: KnowledgeSet) -> None:
    plans: list[Plan] = []
    tap = PlanTap(make_planner("grounded"), plans.append)
    run = run_instruction("Could you please find an apple and a banana?", house.site, tables, tap,
                          SimulatedHousehold(house).backends())
    assert [(p.instruction, p.planner, [s.object for s in p.decomposition.subtasks]) for p in plans] \
        == [(run.instruction, "grounded", ["apple", "banana"])]
    assert plans[0].allocation == run.initial_allocation and run.initial_allocation


def test_the_plan_tap_tells_a_plan_with_nothing_allocated(house: Scenario, tables: KnowledgeSet) -> None:
    plans: list[Plan] = []
    run = run_instruction("Bring me a unicorn.", house.site, tables,
                          PlanTap(make_planner("grounded"), plans.append),
                          SimulatedHousehold(house).backends())
    assert not run.subtasks and [(p.decomposition.subtasks, p.allocation) for p in plans] == [([], {})]


def test_without_a_server_the_watch_only_keeps_what_the_robots_reported(house: Scenario,
                                                                         tables: KnowledgeSet) -> None:
    watch = FleetWatch()
    planner = make_planner("grounded")
    assert watch.planner(planner) is planner
    assert watch(house.site, tables) is None
    assert watch.site is house.site and watch.knowledge is tables
