"""The planners on the embedded model (SmolLM2-135M) with learned knowledge: real runs."""

from __future__ import annotations

import pytest

from onsite.context import planning_view
from onsite.execution.executor import Executor
from onsite.knowledge_sets import resolve_knowledge
from onsite.language import make_model
from onsite.language.base import ChatModel
from onsite.pipeline import RunResult, run_simulated
from onsite.planning.events import GroundedStep, PlannerEvent
from onsite.planning.planners.registry import make_planner
from onsite.planning.sequence.dialogue import DialogueSequencer
from onsite.planning.sequence.grounded import GroundedSequencer, SubtaskStatus
from onsite.planning.types import make_subtasks
from onsite.scenario import load_scenario
from onsite.sim.household import SimulatedHousehold

pytestmark = pytest.mark.slow
SCENARIO = load_scenario("paper_house")


@pytest.fixture(scope="module")
def model() -> ChatModel:
    m = make_model("local", cache=False)
    m.setup()
    return m


def _run(instruction: str, planner: str, model: ChatModel) -> RunResult:
    knowledge = resolve_knowledge("learned", SCENARIO, seed=0)
    return run_simulated(instruction, SCENARIO, knowledge, make_planner(planner, model=model),
                           knowledge_name="learned", seed=0)


def test_hybrid_explicit_smoothie(model: ChatModel) -> None:
    r = _run("I want to make a fruit smoothie, so please find an apple and a banana", "hybrid", model)
    assert [s.object for s in r.subtasks] == ["apple", "banana"]
    assert {s.object: r.allocation[s.id].robot for s in r.subtasks} == {"apple": "robot1",
                                                                        "banana": "robot2"}
    assert r.success and r.llm["calls"] >= 1 and r.llm["prompt_tokens"] > 0


def test_hybrid_ambiguous_bath(model: ChatModel) -> None:
    r = _run("Get ready for a bath", "hybrid", model)
    objects = {s.object for s in r.subtasks}
    assert objects and objects <= set(SCENARIO.objects)
    assert objects & {"body_sponge", "bath_slipper", "towel"}
    assert all(s.inferred and s.reason for s in r.subtasks)
    for s in r.subtasks:  # every allocation is where the knowledge puts the object
        assert r.allocation[s.id].robot in SCENARIO.robots_reaching(SCENARIO.objects[s.object].room)
    assert all(r.robots[a.robot].steps for a in r.allocation.values())


def test_paper_dialogue_sequencer_closes_the_loop(model: ChatModel) -> None:
    ctx = planning_view(SCENARIO.site, resolve_knowledge("learned", SCENARIO, seed=0))
    events: list[PlannerEvent] = []
    view = ctx.robots["robot2"]
    seq = DialogueSequencer(view, model, events, max_steps=8)
    seq.add(make_subtasks(["banana"])[0])
    world = SimulatedHousehold(SCENARIO, seed=0)
    trace = Executor(world.backends(), {r: v.skills for r, v in ctx.robots.items()}).run(
        {"robot1": GroundedSequencer(ctx.robots["robot1"]), "robot2": seq})
    steps = trace.robots["robot2"].steps
    assert 1 <= len(steps) <= 8 and steps[0].skill == "navigation"
    assert all(s.argument == "banana" for s in steps if s.skill in ("object_detection", "pick"))
    places = {*view.places, *view.map.rooms}
    assert all(s.argument in places for s in steps if s.skill == "navigation")
    assert all(s.argument == view.gather for s in steps if s.skill == "place")
    # the result is what the robot did: delivered exactly when a place succeeded, else a reason
    result = seq.results()[0]
    placed = any(s.skill == "place" and s.outcome == "succeeded" for s in steps)
    assert (result.status is SubtaskStatus.DELIVERED) == placed
    assert result.status in (SubtaskStatus.DELIVERED, SubtaskStatus.FAILED)
    assert placed or result.reason
    # every step is the model's or, its proposal having failed, the grounded policy's (recorded)
    grounded = [e for e in events if isinstance(e, GroundedStep)]
    assert all(e.robot == "robot2" for e in grounded) and len(grounded) <= len(steps)
    assert model.usage.calls >= len(steps)
