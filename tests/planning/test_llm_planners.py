"""The language-model planners with a scripted model: prompts, repairs, fallbacks, overrides."""

from __future__ import annotations

import json

import pytest

from onsite.context import PlanningContext, planning_view
from onsite.knowledge_sets import paper_tables
from onsite.language import ScriptedModel
from onsite.language.types import Message
from onsite.pipeline import run_simulated
from onsite.planning.events import Invalid
from onsite.planning.planners.registry import make_planner
from onsite.planning.types import make_subtasks
from onsite.scenario import load_scenario


@pytest.fixture(scope="module")
def ctx() -> PlanningContext:
    return planning_view(load_scenario("paper_house").site, paper_tables())


def assign(*pairs: tuple[str, str]) -> str:
    return json.dumps({"assignments": [{"subtask": s, "robot": r} for s, r in pairs]})


def test_paper_decomposition_resolves_aliases(ctx: PlanningContext) -> None:
    reply = json.dumps({"subtasks": [{"object": "toothpaste", "reason": "teeth"},
                                     {"object": "tooth_paste", "reason": "again"},
                                     {"object": "grapes", "reason": "fruit"}]})
    planner = make_planner("paper", model=ScriptedModel([reply]))
    d = planner.decompose("get ready to brush teeth and snack", ctx)
    assert [s.object for s in d.subtasks] == ["tooth_paste", "muscat"]
    assert d.subtasks[0].inferred and d.subtasks[0].reason == "teeth"


def test_invalid_answer_is_repaired_once(ctx: PlanningContext) -> None:
    good = json.dumps({"subtasks": [{"object": "towel", "reason": "dry off"}]})
    model = ScriptedModel(['{"subtasks": [{"object": "rubber duck", "reason": "fun"}]}', good])
    planner = make_planner("paper", model=model)
    d = planner.decompose("prepare a bath", ctx)
    assert [s.object for s in d.subtasks] == ["towel"]
    assert [e.event for e in planner.events] == ["invalid", "repaired"]
    assert isinstance(planner.events[0], Invalid) and "rubber duck" in planner.events[0].problem
    told = model.requests[1].messages[-1]["content"]
    assert "invalid" in told and "rubber duck" in told


def test_second_failure_falls_back_to_the_lexicon(ctx: PlanningContext) -> None:
    planner = make_planner("paper", model=ScriptedModel(["Sure! Here you go.", "[]"]))
    d = planner.decompose("find the apple", ctx)
    assert [s.object for s in d.subtasks] == ["apple"]
    assert [e.event for e in planner.events] == ["invalid", "fallback", "lexicon fallback"]


def test_prose_around_json_is_accepted(ctx: PlanningContext) -> None:
    reply = 'Here is the plan:\n```json\n{"assignments": [{"subtask": "s1", "robot": "robot2"}]}\n```'
    planner = make_planner("paper", model=ScriptedModel([reply]))
    alloc = planner.allocate(make_subtasks(["banana"]), ctx)
    assert alloc["s1"].robot == "robot2"


def test_paper_follows_the_model_hybrid_overrides_with_numbers(ctx: PlanningContext) -> None:
    subtasks = make_subtasks(["apple", "banana"])
    wrong = assign(("s1", "robot2"), ("s2", "robot2"))
    paper = make_planner("paper", model=ScriptedModel([wrong]))
    assert paper.allocate(subtasks, ctx)["s1"].robot == "robot2"
    hybrid = make_planner("hybrid", model=ScriptedModel([wrong]))
    alloc = hybrid.allocate(subtasks, ctx)
    assert alloc["s1"].robot == "robot1" and alloc["s2"].robot == "robot2"
    override = [e.model_dump() for e in hybrid.events if e.event == "override"]
    assert override == [{"stage": "verify", "event": "override", "subtask": "s1", "object": "apple",
                         "proposed": "robot2", "chosen": "robot1",
                         "scores": {"robot1": 1.0, "robot2": 0.0}}]
    assert "marginal 1.000" in alloc["s1"].reason


def test_allocation_missing_a_subtask_falls_back_to_grounded(ctx: PlanningContext) -> None:
    partial = assign(("s1", "robot1"))
    planner = make_planner("paper", model=ScriptedModel([partial, partial]))
    alloc = planner.allocate(make_subtasks(["apple", "cup"]), ctx)
    assert alloc["s2"].robot == "robot2"
    assert planner.events[-1].model_dump() == {"stage": "allocate", "event": "grounded fallback"}


def test_commonsense_scores_places_not_probabilities(ctx: PlanningContext) -> None:
    def scores(messages: list[Message], options: list[str]) -> list[float]:
        neutral = "is it usually" in messages[0]["content"]
        return [1.0 if o.strip() == "kitchen" and not neutral else 0.0 for o in options]

    planner = make_planner("commonsense", model=ScriptedModel([], scores=scores))
    alloc = planner.allocate(make_subtasks(["banana"]), ctx)  # banana is really on 2F
    assert alloc["s1"].robot == "robot1" and "kitchen" in alloc["s1"].reason


def test_commonsense_without_scoring_asks_the_model(ctx: PlanningContext) -> None:
    model = ScriptedModel([assign(("s1", "robot2"))])
    alloc = make_planner("commonsense", model=model).allocate(make_subtasks(["apple"]), ctx)
    assert alloc["s1"].robot == "robot2"
    prompt = model.requests[0].messages[0]["content"]
    assert "List of probabilities" not in prompt and "kitchen" in prompt


def test_ambiguous_instruction_infers_the_best_calibrated_label(ctx: PlanningContext) -> None:
    def scores(messages: list[Message], options: list[str]) -> list[float]:
        bath = "bath" in messages[0]["content"]
        return [5.0 if bath and o.strip() == "body sponge" else 0.1 * (i % 3)
                for i, o in enumerate(options)]

    planner = make_planner("hybrid", model=ScriptedModel([], scores=scores))
    d = planner.decompose("Prepare for a bath", ctx)
    assert [s.object for s in d.subtasks] == ["body_sponge"]
    assert all(s.inferred and s.reason for s in d.subtasks)


def test_the_paper_planner_infers_nothing_for_a_thing_no_robot_knows(ctx: PlanningContext) -> None:
    planner = make_planner("paper", model=ScriptedModel(['{"subtasks": [{"object": "pig_doll"}]}']))
    d = planner.decompose("find a unicorn", ctx)
    assert d.subtasks == [] and any("unicorn" in n for n in d.notes)


def test_grounded_with_a_model_uses_a_commonsense_prior_for_unseen_objects() -> None:
    s = load_scenario("paper_house")
    knowledge = paper_tables()
    del knowledge["robot2"].objects["cup"]
    ctx = planning_view(s.site, knowledge)

    def scores(messages: list[Message], options: list[str]) -> list[float]:
        neutral = "is it usually" in messages[0]["content"]
        return [2.0 if o.strip() == "parent room" and not neutral else 0.0 for o in options]

    planner = make_planner("grounded", model=ScriptedModel([], scores=scores))
    a = planner.allocate(make_subtasks(["cup"]), ctx)["s1"]
    assert a.unknown and a.robot == "robot2" and "parent_room" in a.reason


def _dialogue_model(proposals: list[str]) -> ScriptedModel:
    return ScriptedModel([json.dumps({"call": p}) if p.endswith(")") else p for p in proposals])


def test_paper_dialogue_runs_a_subtask_and_takes_over_invalid_steps() -> None:
    s = load_scenario("paper_house")
    decomposition = json.dumps({"subtasks": [{"object": "banana", "reason": "asked"}]})
    steps = ["navigation (parent_room)", "object_detection (banana)",
             "fly (moon)", "launch (rocket)",  # invalid twice: the grounded step is taken
             "navigation (front_of_stairs)", "place (front_of_stairs)"]
    model = _dialogue_model([decomposition, assign(("s1", "robot2")), *steps])
    planner = make_planner("paper", model=model)
    r = run_simulated("find a banana", s, paper_tables(), planner, seed=1)
    calls = [(st.skill, st.argument) for st in r.robots["robot2"].steps]
    assert calls[:3] == [("navigation", "parent_room"), ("object_detection", "banana"),
                         ("pick", "banana")]
    assert r.success and r.delivered == ["banana"]
    assert {"stage": "plan", "event": "grounded step", "robot": "robot2",
            "call": "pick (banana)"} in [e.model_dump(exclude_none=True) for e in r.events]
    # the dialogue format: each outcome is the next user turn
    last = model.requests[-1].messages
    assert last[-2:] == [{"role": "assistant", "content": "navigation (front_of_stairs)"},
                         {"role": "user", "content": "succeeded"}]
