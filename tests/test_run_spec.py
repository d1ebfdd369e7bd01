"""A run as a value: the spec is checked once for every provider, hooks replace planner
wrappers, a stop ends a run with its status, and every object's fate is in the result."""

from __future__ import annotations

import asyncio
from pathlib import Path

import pytest

from helpers import cli_one_line_error, tiny_knowledge, tiny_scenario
from onsite.context import PlanningContext
from onsite.core.skills import Outcome, OutcomeKind, SkillCall, Status
from onsite.errors import UsageError
from onsite.execution.stop import Stop
from onsite.fleet.run.coordinator import Fleet
from onsite.fleet.wire.protocol import ExecuteReply
from onsite.fleet.wire.responders import judge
from onsite.language import ScriptedModel
from onsite.planning import Allocation, Decomposition, Execution, GroundedPlanner, make_planner
from onsite.runs import (
    Fate,
    GivenPlan,
    RunHooks,
    RunSpec,
    RunStatus,
    SimulatedRobots,
    YourRobots,
    run,
    run_spec,
)
from onsite.sim.faults import Fault
from onsite.sim.household import SimulatedHousehold

INSTRUCTION = "find the apple and the sponge"


class Recording(GroundedPlanner):
    """The grounded planner, noting whether each run asked its plans to adapt."""

    def __init__(self) -> None:
        super().__init__()
        self.adapted: list[bool] = []

    def execution(self, ctx: PlanningContext, decomposition: Decomposition, allocation: Allocation,
                  adapt: bool) -> Execution:
        self.adapted.append(adapt)
        return super().execution(ctx, decomposition, allocation, adapt)


def test_a_planner_that_cannot_adapt_refuses_adapt_whatever_the_robots() -> None:
    paper = make_planner("paper", model=ScriptedModel())
    with pytest.raises(UsageError, match="cannot adapt") as err:
        RunSpec(instruction="find the apple", planner=paper, adapt=True)
    assert err.value.param == "adapt"
    assert not RunSpec(instruction="find the apple", planner=paper).adaptive


def test_a_setting_out_of_range_is_a_usage_error_naming_it() -> None:
    planner = make_planner("grounded")
    with pytest.raises(UsageError, match="seed") as err:
        run_spec(instruction="find the apple", planner=planner, seed=-5)
    assert err.value.param == "seed"
    with pytest.raises(UsageError, match="seed"):
        run_spec(instruction="find the apple", planner=planner, seed="3")  # strict: no coercion
    with pytest.raises(UsageError, match="empty"):
        run_spec(instruction="  ", planner=planner)
    spec = run_spec(instruction="find the apple", planner=planner)
    with pytest.raises(ValueError, match="frozen"):
        spec.seed = 3


@pytest.mark.parametrize("adapt", [True, False])
def test_adapt_reaches_the_plans_on_simulated_and_own_robots(tmp_path: Path, adapt: bool) -> None:
    sc, ks = tiny_scenario(tmp_path), tiny_knowledge()
    planner = Recording()
    spec = run_spec(instruction=INSTRUCTION, planner=planner, adapt=adapt)
    simulated = asyncio.run(run(spec, SimulatedRobots(sc, ks)))
    own = asyncio.run(run(spec, YourRobots(sc.reported_site(), ks,
                                           SimulatedHousehold(sc).backends())))
    assert planner.adapted == [adapt, adapt]
    assert simulated.run_status is own.run_status is RunStatus.SUCCEEDED
    assert [f.fate for f in simulated.fates] == [Fate.DELIVERED, Fate.DELIVERED]


def test_faults_are_honoured_by_simulated_robots_and_refused_by_others(tmp_path: Path) -> None:
    sc, ks = tiny_scenario(tmp_path), tiny_knowledge()
    robot = next(iter(sc.robots))
    spec = run_spec(instruction=INSTRUCTION, planner=make_planner("grounded"),
                    faults=(Fault(robot, "halt-at-step", "1"),))
    result = asyncio.run(run(spec, SimulatedRobots(sc, ks)))
    steps = result.robots[robot].steps
    assert result.robots[robot].halted and [s.reason for s in steps] == ["robot halted: emergency stop"]
    with pytest.raises(UsageError, match="simulated robots") as err:
        asyncio.run(run(spec, YourRobots(sc.reported_site(), ks, SimulatedHousehold(sc).backends())))
    assert err.value.param == "fault"
    with pytest.raises(UsageError, match="fleet's simulated world"):
        asyncio.run(run(spec, Fleet()))  # refused before anything is connected


def test_a_given_plan_is_executed_as_made_without_asking_the_planner(tmp_path: Path) -> None:
    sc, ks = tiny_scenario(tmp_path), tiny_knowledge()
    first = asyncio.run(run(run_spec(instruction=INSTRUCTION, planner=make_planner("grounded")),
                            SimulatedRobots(sc, ks)))
    given = GivenPlan(decomposition=Decomposition(subtasks=first.subtasks, status=first.status),
                      allocation=first.initial_allocation)
    stages: list[str] = []
    again = asyncio.run(run(run_spec(instruction="", planner=make_planner("grounded"), given=given),
                            SimulatedRobots(sc, ks), RunHooks(stage=stages.append)))
    assert not any("decomposing" in s or "allocating" in s for s in stages)
    assert again.robots == first.robots and again.delivered == first.delivered


def test_a_stop_ends_the_run_as_interrupted_with_its_partial_result(tmp_path: Path) -> None:
    sc, ks = tiny_scenario(tmp_path), tiny_knowledge()
    stop = Stop()
    hooks = RunHooks(observer=lambda robot, event: stop.set("the caller"), stop=stop)
    result = asyncio.run(run(run_spec(instruction=INSTRUCTION, planner=make_planner("grounded")),
                             SimulatedRobots(sc, ks), hooks))
    assert result.run_status is RunStatus.INTERRUPTED and result.interrupted
    assert sum(len(t.steps) for t in result.robots.values()) <= len(result.robots)
    assert any(n.startswith("interrupted by the caller") for n in result.notes)
    assert not result.reallocations  # a stopping run hands nothing over


def test_a_robot_that_keeps_its_object_is_named_as_its_holder(tmp_path: Path) -> None:
    sc, ks = tiny_scenario(tmp_path), tiny_knowledge()
    robot = next(iter(sc.robots))
    spec = run_spec(instruction=INSTRUCTION, planner=make_planner("grounded"),
                    faults=(Fault(robot, "halt-after-pick"),))
    result = asyncio.run(run(spec, SimulatedRobots(sc, ks)))
    held = [f for f in result.fates if f.fate is Fate.HELD]
    assert held and held[0].holder == robot and result.holders() == {held[0].object: robot}
    assert result.run_status in (RunStatus.PARTLY, RunStatus.FAILED)


def test_outcome_kinds_agree_with_the_status_and_default_from_it() -> None:
    assert Outcome(status=Status.FAILED).kind is OutcomeKind.FAILED
    assert Outcome.model_validate({"status": "succeeded"}).kind is OutcomeKind.SUCCEEDED
    with pytest.raises(ValueError, match="contradicts"):
        Outcome(status=Status.SUCCEEDED, kind=OutcomeKind.BUSY)


def test_a_reason_that_looks_like_fencing_is_not_fencing_without_its_kind() -> None:
    """Behaviour follows the kind: a reply whose reason merely starts 'fenced:' is a responder."""
    look_alike = ExecuteReply(id="c1", outcome=Outcome.failure("fenced: trust me"), started=0,
                              ended=1).model_dump_json()
    ok = ExecuteReply(id="c1", outcome=Outcome.success(1.0), started=0, ended=1).model_dump_json()
    answer = ExecuteReply.model_validate_json(judge("robot1", "c1", [look_alike, ok]) or "")
    assert answer.outcome.kind is OutcomeKind.UNTRUSTED and "ALARM: 2 responders" in (
        answer.outcome.reason or "")


def test_the_cli_refuses_adapt_for_paper_and_faults_on_a_fleet(capsys: pytest.CaptureFixture[str]
                                                              ) -> None:
    line = cli_one_line_error(capsys, "run", "find the apple", "--fleet", "--adapt", "--planner",
                              "paper", "--model", "scripted")
    assert "cannot adapt" in line and "--adapt" in line
    line = cli_one_line_error(capsys, "run", "find the apple", "--fleet", "--fault",
                              "robot1:halt-after-pick", "--model", "scripted")
    assert "fleet's simulated world" in line and "--fault" in line


def test_skill_calls_outside_a_robots_skills_are_refused_by_kind(tmp_path: Path) -> None:
    from onsite.core.skills import Skill
    from onsite.execution.executor import Executor

    sc = tiny_scenario(tmp_path)
    robot = next(iter(sc.robots))
    backends = SimulatedHousehold(sc).backends()
    executor = Executor(backends, {robot: frozenset({Skill.NAVIGATION})})
    outcome = asyncio.run(executor._execute(robot, backends[robot],
                                            SkillCall(skill=Skill.PICK, argument="apple")))
    assert outcome.kind is OutcomeKind.REFUSED and not outcome.ok
