"""The public conformance checks, on the built-in backends and planners and on broken ones."""

from __future__ import annotations

from dataclasses import dataclass
from typing import cast

import pytest

import onsite
from onsite.context import PlanningContext, planning_view
from onsite.core.skills import Outcome, Skill, SkillCall, Status
from onsite.execution.backend import BlockingRobotBackend, Whereabouts
from onsite.knowledge_sets import paper_tables
from onsite.language import ScriptedModel
from onsite.planning.planners.grounded import GroundedPlanner
from onsite.planning.planners.registry import PLANNERS, make_planner, uses_model
from onsite.planning.types import Allocation, Assignment, Subtask
from onsite.scenario import load_scenario
from onsite.sim.household import SimulatedHousehold
from onsite.testing import ConformanceError, check_backend, check_planner

SCENARIO = load_scenario("paper_house")
CTX = planning_view(SCENARIO.site, paper_tables())
CALLS = [SkillCall(skill=Skill.NAVIGATION, argument="kitchen"),
         SkillCall(skill=Skill.OBJECT_DETECTION, argument="apple"),
         SkillCall(skill=Skill.PICK, argument="apple")]


def test_the_simulated_robots_conform() -> None:
    world = SimulatedHousehold(SCENARIO, seed=0)
    outcomes = check_backend(world.robot("robot1"), CALLS)
    assert [o.status for o in outcomes][:2] == [Status.SUCCEEDED, Status.SUCCEEDED]


@pytest.mark.parametrize("name", list(PLANNERS))
def test_every_registered_planner_conforms(name: str) -> None:
    model = ScriptedModel(["{}"] * 40, scores=lambda messages, options: [0.0] * len(options))
    planner = make_planner(name, model=model if uses_model(name) else None)
    decomposition = check_planner(planner, CTX)
    assert [st.object for st in decomposition.subtasks] == ["apple", "banana"]


class Silent(BlockingRobotBackend):
    robot = "robot1"

    def execute(self, call: SkillCall) -> Outcome:
        return Outcome.model_construct(status=Status.FAILED, duration=-1.0)  # unchecked, as a bug's


class Raising(BlockingRobotBackend):
    robot = "robot1"

    def execute(self, call: SkillCall) -> Outcome:
        raise RuntimeError("motor fault")


def test_a_backend_breaking_the_contract_is_named_with_every_problem() -> None:
    with pytest.raises(ConformanceError) as err:
        check_backend(Silent(), CALLS[:1])
    assert "failed without a reason" in str(err.value) and "duration -1.0" in str(err.value)
    with pytest.raises(ConformanceError, match="raised RuntimeError: motor fault"):
        check_backend(Raising(), CALLS[:1])


@dataclass
class Greedy(GroundedPlanner):
    """Gives everything to a robot that does not exist."""

    def allocate(self, subtasks: list[Subtask], ctx: PlanningContext) -> Allocation:
        return {st.id: Assignment(robot="robot9", reason="why not") for st in subtasks}


def test_a_planner_allocating_to_an_unknown_robot_is_refused() -> None:
    with pytest.raises(ConformanceError, match="'robot9', not a robot that can act"):
        check_planner(Greedy(), CTX)


def test_the_front_door_runs_the_demo() -> None:
    sc = onsite.load_scenario("paper_house")
    result = onsite.run_simulated("Could you please find an apple and a banana?", sc,
                                  onsite.resolve_knowledge("paper_tables", sc),
                                  onsite.make_planner("grounded"))
    assert result.success and sorted(result.delivered) == ["apple", "banana"]
    assert issubclass(onsite.UsageError, onsite.OnsiteError)
    with pytest.raises(AttributeError):
        _ = onsite.nothing_here


class Declares(BlockingRobotBackend):
    """Says what it may: its expected durations and where it is, both wrong."""

    robot = "robot1"

    def __init__(self) -> None:
        self.expected = {Skill.NAVIGATION: float("inf")}

    def execute(self, call: SkillCall) -> Outcome:
        return Outcome.success(duration=1.0)

    def whereabouts(self) -> Whereabouts:
        return Whereabouts(room=None, held=cast(tuple[str, ...], (3,)))  # a wrong one, on purpose


def test_what_a_backend_declares_is_checked() -> None:
    with pytest.raises(ConformanceError) as err:
        check_backend(Declares(), CALLS[:1])
    assert "expected {<Skill.NAVIGATION: 'navigation'>: inf}: give finite seconds" in str(err.value)
    assert "held are names" in str(err.value)


def test_a_backend_that_declares_nothing_has_the_defaults() -> None:
    robot = Raising()
    assert robot.expected is None and robot.whereabouts() == Whereabouts()
