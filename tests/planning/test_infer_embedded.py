"""Inference on the embedded model (SmolLM2-135M), on a small home so calibration stays quick."""

from __future__ import annotations

from pathlib import Path

import pytest

from helpers import tiny_knowledge, tiny_scenario
from onsite.context import PlanningContext, planning_view
from onsite.language import make_model
from onsite.language.base import ChatModel
from onsite.planning.planners.grounded import GroundedPlanner
from onsite.planning.types import DecompositionStatus

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def model() -> ChatModel:
    m = make_model("local", cache=False)
    m.setup()
    return m


@pytest.fixture
def tiny(tmp_path: Path) -> PlanningContext:
    return planning_view(tiny_scenario(tmp_path).site, tiny_knowledge())


def test_a_bath_request_infers_the_sponge(model: ChatModel, tiny: PlanningContext) -> None:
    planner = GroundedPlanner(model=model)
    d = planner.decompose("Get ready for a bath.", tiny)
    assert [s.object for s in d.subtasks] == ["sponge"] and d.subtasks[0].inferred
    assert "b_bath" in (d.subtasks[0].reason or "")
    assert planner.allocate(d.subtasks, tiny)[d.subtasks[0].id].robot == "r2"


def test_an_unknown_thing_is_refused_without_asking_the_model(model: ChatModel,
                                                              tiny: PlanningContext) -> None:
    before = model.usage.calls
    d = GroundedPlanner(model=model).decompose("Find a unicorn.", tiny)
    assert d.status is DecompositionStatus.NO_KNOWN_OBJECTS and "unicorn" in d.notes[0]
    assert model.usage.calls == before


def test_a_request_for_several_things_infers_several(model: ChatModel) -> None:
    from onsite.knowledge_sets import resolve_knowledge
    from onsite.scenario import load_scenario

    scenario = load_scenario("paper_house")
    house = planning_view(scenario.site, resolve_knowledge("learned", scenario, seed=0))
    d = GroundedPlanner(model=model).decompose("The baby wants a stuffed animal.", house)
    objects = [s.object for s in d.subtasks]
    assert len(objects) > 1 and set(objects) <= {"penguin_doll", "sheep_doll", "pig_doll"}
    assert all(s.inferred and "relevance z" in (s.reason or "") for s in d.subtasks)
    assert any("like " in (s.reason or "") for s in d.subtasks[1:])
