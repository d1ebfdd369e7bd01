"""A run's numbers stay within their bounds as the run makes them: a skill takes at most a day, no
step ends past the run's clock limit, a robot's steps are numbered within theirs; so a long or
slow run ends with what it did, never with a validation error midway."""

from __future__ import annotations

from pathlib import Path

import pytest

from helpers import tiny_scenario_dict, write_scenario
from onsite.core.numbers import MAX_DURATION, MAX_ROBOT_STEPS, MAX_RUN_SECONDS
from onsite.core.skills import Outcome, Skill, SkillCall
from onsite.core.tasks import Subtask, SubtaskResult
from onsite.execution.backend import BlockingRobotBackend
from onsite.execution.clock import SimulatedClock
from onsite.execution.executor import LAST_START, Executor
from onsite.knowledge_sets import resolve_knowledge
from onsite.pipeline import run_simulated
from onsite.planning.planners.registry import make_planner
from onsite.scenario import load_scenario
from onsite.viz.runfile import read_run


class DayLong(BlockingRobotBackend):
    """Every call succeeds after the longest a skill may take."""

    robot = "r1"

    def execute(self, call: SkillCall) -> Outcome:
        return Outcome.success(MAX_DURATION)


class Endless:
    """A sequencer that always has one more navigation to make."""

    robot, blocking = "r1", False

    def add(self, subtask: Subtask) -> None: ...
    def next_call(self) -> SkillCall | None:
        return SkillCall(skill=Skill.NAVIGATION, argument="far")
    def observe(self, call: SkillCall, outcome: Outcome) -> None: ...
    def unfinished(self) -> list[Subtask]:
        return []
    def drop_unfinished(self) -> list[Subtask]:
        return []
    def results(self) -> list[SubtaskResult]:
        return []


class Late(SimulatedClock):
    """A simulated clock that starts three days before the last start a run allows."""

    def start(self, robots: list[str]) -> None:
        super().start(robots)
        self._now = LAST_START - 3 * MAX_DURATION


def test_a_robot_halts_before_a_call_that_could_end_past_the_run_clock_limit() -> None:
    executor = Executor({"r1": DayLong()}, {"r1": frozenset(Skill)}, clock=Late(),
                        max_steps=MAX_ROBOT_STEPS)
    trace = executor.run({"r1": Endless()})
    robot = trace.robots["r1"]
    assert len(robot.steps) == 4 and robot.halted  # 3 days to the last start, then one past it
    assert robot.halt_reason is not None and "clock limit" in robot.halt_reason
    assert robot.steps[-1].end <= MAX_RUN_SECONDS


@pytest.mark.parametrize("steps", [0, MAX_ROBOT_STEPS + 1])
def test_a_step_limit_out_of_range_is_refused(steps: int) -> None:
    with pytest.raises(ValueError, match=f"max_steps is {steps}; give 1 to 20,000"):
        Executor({"r1": DayLong()}, {"r1": frozenset(Skill)}, max_steps=steps)


def test_a_trip_longer_than_a_day_times_out_at_a_day_and_the_run_reads_back(tmp_path: Path) -> None:
    data = tiny_scenario_dict()
    zone = data["zones"][0]
    zone["rooms"][2]["rect"] = [90_000, 0, 90_002, 2]  # the den 90 km away: 50 h at 0.5 m/s
    data["simulator"]["speed"] = 0.5
    scenario = load_scenario(write_scenario(tmp_path, data))
    run = run_simulated("bring the apple", scenario, resolve_knowledge("learned:5", scenario),
                        make_planner("grounded"))
    far = [s for s in run.robots["r1"].steps if s.argument == "a_den"]
    assert far and all(s.end - s.start == pytest.approx(MAX_DURATION) for s in far)
    assert all("navigation timed out" in (s.reason or "") for s in far)
    assert "apple" in run.undelivered
    path = tmp_path / "run.json"
    path.write_text(run.model_dump_json())
    assert read_run(path).makespan == run.makespan


def test_a_measured_duration_just_past_a_day_is_a_day_and_a_broken_one_is_refused() -> None:
    assert Outcome.success(MAX_DURATION + 0.7).duration == MAX_DURATION  # a day's timeout, cancelled
    assert Outcome.failure("timed out", duration=MAX_DURATION + 3).duration == MAX_DURATION
    for broken in (float("nan"), float("inf"), -1.0):
        with pytest.raises(ValueError, match="duration"):
            Outcome.success(broken)
