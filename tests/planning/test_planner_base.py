"""The Planner base: it builds every robot's sequencer and the run's adapter, and an adaptive
run is either honoured by a planner or refused with its reason."""

from __future__ import annotations

import pytest

from onsite.context import PlanningContext, planning_view
from onsite.core.tasks import Subtask
from onsite.errors import UsageError
from onsite.knowledge_sets import paper_tables
from onsite.language import ScriptedModel
from onsite.pipeline import plan, run_simulated
from onsite.planning import (
    Adaptation,
    Allocation,
    Assignment,
    BeliefSequencer,
    DialogueSequencer,
    GroundedSequencer,
    Planner,
    PlannerWrapper,
    make_planner,
    planner_names,
    uses_model,
)
from onsite.scenario import load_scenario

SCENARIO = load_scenario("paper_house")
CTX = planning_view(SCENARIO.site, paper_tables())
ASK = "Could you please find an apple and a banana?"


def _planner(name: str) -> Planner:
    model = ScriptedModel(["{}"] * 20, scores=lambda messages, options: [0.0] * len(options))
    made = make_planner(name, model=model if uses_model(name) else None)
    assert isinstance(made, Planner)
    return made


@pytest.mark.parametrize("name", [n for n in planner_names() if n != "paper"])
def test_every_other_planner_adapts_when_asked(name: str) -> None:
    planner = _planner(name)
    decomposition, allocation = plan(ASK, CTX, planner)
    assert planner.adapts(True)
    adaptive = planner.execution(CTX, decomposition, allocation, adapt=True)
    assert isinstance(adaptive.adapter, Adaptation)
    assert all(isinstance(s, BeliefSequencer) for s in adaptive.sequencers.values())
    fixed = planner.execution(CTX, decomposition, allocation, adapt=False)
    assert fixed.adapter is None
    loaded = {r: [st.id for st in s.unfinished()] for r, s in fixed.sequencers.items()}
    assert loaded == {r: [sid for sid, a in allocation.items() if a.robot == r] for r in CTX.robots}


def test_the_paper_planner_refuses_to_adapt_before_asking_the_model() -> None:
    model = ScriptedModel([])
    planner = make_planner("paper", model=model)
    with pytest.raises(UsageError, match="cannot adapt its plans while they run: the language "
                                         "model plans each robot's steps") as err:
        run_simulated(ASK, SCENARIO, paper_tables(), planner, adapt=True)
    assert err.value.param == "adapt" and model.usage.calls == 0
    assert not planner.adapts(None) and not planner.adapts(False)


def test_the_paper_planner_keeps_its_dialogue_when_not_adapting() -> None:
    planner = make_planner("paper", model=ScriptedModel([]))
    execution = planner.execution(CTX, *plan(ASK, CTX, make_planner("grounded")), adapt=False)
    assert all(isinstance(s, DialogueSequencer) for s in execution.sequencers.values())


class FirstRobot(Planner):
    """Everything to the first robot that can act."""

    name = "first_robot"

    def allocate(self, subtasks: list[Subtask], ctx: PlanningContext) -> Allocation:
        robot = next(iter(ctx.active()))
        return {st.id: Assignment(robot=robot, reason="first") for st in subtasks}


def test_a_planner_of_ones_own_needs_only_allocate() -> None:
    with pytest.raises(TypeError, match="abstract method allocate"):
        Planner()  # type: ignore[abstract]
    planner = FirstRobot(seed=3)
    assert planner.seed == 3 and planner.events == [] and not planner.adaptive
    decomposition = planner.decompose(ASK, CTX)
    assert [st.object for st in decomposition.subtasks] == ["apple", "banana"]
    execution = planner.execution(CTX, decomposition, planner.allocate(decomposition.subtasks, CTX),
                                  adapt=False)
    assert all(isinstance(s, GroundedSequencer) for s in execution.sequencers.values())
    assert planner.llm_usage()["calls"] == 0


def test_a_wrapper_delegates_the_whole_protocol() -> None:
    inner = make_planner("optimal")
    wrapped = PlannerWrapper(inner)
    assert wrapped.name == "optimal" and wrapped.adapts(None) and wrapped.events is inner.events
    result = run_simulated(ASK, SCENARIO, paper_tables(), wrapped)
    assert result.success and result.planner == "optimal"
