"""Inference of the objects of requests that name none: words, places, gate, selection, fallbacks."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from helpers import tiny_knowledge, tiny_scenario
from onsite.context import PlanningContext, planning_view
from onsite.knowledge_sets import paper_tables
from onsite.language import ModelError, ScriptedModel
from onsite.language.types import Message
from onsite.planning.decompose.asking import named_phrases
from onsite.planning.decompose.inference import (
    InferenceSettings,
    abstain_bar,
    candidates_for,
    infer_scored,
    select,
)
from onsite.planning.decompose.selection import Scored, seen_together, support_in
from onsite.planning.decompose.words import asked_for, place_hits, place_support, stem
from onsite.planning.events import Calibrating, PlannerEvent
from onsite.planning.planners.grounded import GroundedPlanner
from onsite.planning.types import DecompositionStatus
from onsite.scenario import Scenario


@pytest.fixture(scope="module")
def view(house: Scenario) -> PlanningContext:
    """The house as the planners see it, with the paper's tables."""
    return planning_view(house.site, paper_tables())


@pytest.fixture
def tiny(tmp_path: Path) -> PlanningContext:
    return planning_view(tiny_scenario(tmp_path).site, tiny_knowledge())


def liking(trigger: str, wanted: set[str], bias: str | None = None):  # type: ignore[no-untyped-def]
    """A score function: high for the wanted labels when the request says ``trigger``, and
    ``bias`` high whatever is asked (as a small model likes some labels)."""
    def scores(messages: list[Message], options: list[str]) -> list[float]:
        said = trigger in messages[0]["content"]
        return [(3.0 if o.strip() == bias else 0.0) + (4.0 if said and o.strip() in wanted else 0.0)
                + 0.1 * (i % 3) for i, o in enumerate(options)]
    return scores


class NoCalls(ScriptedModel):
    """A scoring model that fails the test if it is ever asked anything."""

    def __init__(self) -> None:
        super().__init__(scores=lambda m, o: [0.0] * len(o))

    def _complete(self, request):  # type: ignore[no-untyped-def]
        raise AssertionError("the model was asked to complete")

    def _score(self, prompt, continuations):  # type: ignore[no-untyped-def]
        raise AssertionError("the model was asked to score")


@pytest.mark.parametrize(("text", "named"), [
    ("Bring me my laptop.", ["laptop"]),
    ("Where is my wallet? Bring it here.", ["wallet"]),
    ("Could you fetch the phone charger for me", ["phone", "charger"]),
    ("Get me something to drink.", []),
    ("Get ready for a bath", []),
    ("Get what we need to eat dinner", []),
    ("I'm thirsty.", []),
    ("I need to find my way around the city.", []),
    ("Could you please bring me the scissors", ["scissors"]),
    ("I'd like you to fetch my keys", ["keys"]),
    ("Can I have my wallet?", ["wallet"]),
    ("Could I get a hammer?", ["hammer"]),
    ("Do we have any batteries?", ["batteries"]),
    ("Would you mind bringing the laptop?", ["laptop"]),
    ("Have you seen my glasses?", ["glasses"]),
    ("Pick up my jacket, please.", ["jacket"]),
    ("Can you look for my passport?", ["passport"]),
    ("I'm looking for the broom.", ["broom"]),
    ("Show me the vase.", ["vase"]),
    ("I need my phone charger.", ["phone", "charger"]),
    ("I'd like my reading glasses.", ["reading", "glasses"]),
    ("Where did I leave my wallet?", ["wallet"]),
    ("Any idea where the scissors are?", ["scissors"]),
    ("Bring me a snack.", ["snack"]),
    ("I want to take a bath.", []),
    ("Take a look at this.", []),
    ("I have a cold and a fever.", []),
    ("I need a drink.", []),
    ("My phone is nearly dead, I need the charger.", ["charger"]),
    ("A lazy evening in front of the telly, get me comfy.", []),
    ("I'd like the table set for four.", []),
    ("Get the table ready for dinner.", []),
    ("I want the room tidied.", []),
    ("Could you bring me the red cushion?", ["red", "cushion"]),
    ("Fetch the hammer I used yesterday.", ["hammer"]),
    ("Bring me the laptop on the desk.", ["laptop"]),
    ("Any idea where my wallet went?", ["wallet"]),
    ("Have you seen my reading glasses anywhere?", ["reading", "glasses"]),
    ("I want to study for my exam.", []),
    ("I'm getting ready for school.", []),
])
def test_asked_for_finds_the_named_thing(text: str, named: list[str]) -> None:
    assert asked_for(text) == named


@pytest.mark.parametrize("text", ["Bring me a snack.", "Can I have something sweet?",
                                  "Could you get me some cleaning supplies?"])
def test_a_kind_of_thing_no_label_names_leaves_every_label(view: PlanningContext,
                                                           text: str) -> None:
    assert sorted(candidates_for(text, view)[0]) == sorted(view.labels)


@pytest.mark.parametrize("text", ["Can I have my wallet?", "Have you seen my glasses?",
                                  "Where did I leave my passport?"])
def test_a_particular_thing_no_robot_knows_is_refused(view: PlanningContext, text: str) -> None:
    labels, note = candidates_for(text, view)
    assert labels == [] and note is not None and note.startswith("no robot knows")


@pytest.mark.parametrize(("text", "named"), [
    ("Bring me an apple and my laptop.", [["apple"], ["laptop"]]),
    ("Could you find the apples and also the mug?", [["apples"], ["mug"]]),
    ("Get me a banana or my phone charger, please", [["banana"], ["phone", "charger"]]),
    ("Bring me the apple for my mother.", [["apple"]]),
    ("I'm thirsty.", []),
])
def test_named_phrases_lists_every_thing_named(text: str, named: list[list[str]]) -> None:
    assert named_phrases(text) == named


def test_a_thing_no_robot_knows_beside_known_ones_is_left_out_with_a_note(
        view: PlanningContext) -> None:
    d = GroundedPlanner(model=NoCalls()).decompose("Bring me an apple and my laptop.", view)
    assert [s.object for s in d.subtasks] == ["apple"] and d.unresolved == ["laptop"]
    assert d.notes and d.notes[-1].startswith("no robot knows 'laptop': left out")
    both = GroundedPlanner(model=NoCalls()).decompose("Find both the apples and the mug.", view)
    assert [s.object for s in both.subtasks] == ["apple", "cup"] and not both.unresolved


def test_stem_takes_plural_endings_off() -> None:
    assert [stem(w) for w in ["dishes", "berries", "toys", "glass", "shoes"]] == \
        ["dish", "berry", "toy", "glass", "shoe"]


def test_place_words_point_at_the_objects_seen_there(tiny: PlanningContext) -> None:
    hits = place_hits("I want to have a bath", tiny)
    assert [(h.robot, h.place) for h in hits] == [("r2", "b_bath")]
    support = place_support(hits, tiny)
    assert support["sponge"][0] > support["cup"][0] > 0 and "apple" not in support
    assert support["sponge"][1] == "'b_bath' is a word of b_bath (r2)"


def test_a_named_unknown_thing_infers_nothing_and_says_so(view: PlanningContext) -> None:
    model = NoCalls()
    d = GroundedPlanner(model=model).decompose("Find a unicorn.", view)
    assert d.subtasks == [] and d.status is DecompositionStatus.NO_KNOWN_OBJECTS
    assert "no robot knows 'unicorn'" in d.notes[0] and "pig_doll" in d.notes[0]
    assert model.usage.calls == 0


def test_explicit_objects_need_no_model_call(view: PlanningContext) -> None:
    d = GroundedPlanner(model=NoCalls()).decompose("Could you find the apples and a mug?", view)
    assert [s.object for s in d.subtasks] == ["apple", "cup"] and not d.subtasks[0].inferred


def test_a_category_word_keeps_only_the_labels_it_fits(view: PlanningContext) -> None:
    assert sorted(candidates_for("Bring me a toy, please", view)[0]) == \
        ["airplane_toy", "car_toy", "truck_toy"]
    model = ScriptedModel(scores=liking("toy", {"pig doll", "truck toy"}))
    found = infer_scored("Bring me a toy, please", view, model, [])
    assert [o for o, _ in found.objects] == ["truck_toy"]


def test_the_relevant_label_wins_over_one_the_model_always_likes(view: PlanningContext) -> None:
    model = ScriptedModel(scores=liking("teeth", {"tooth paste"}, bias="chips bag"))
    events: list[PlannerEvent] = []
    found = infer_scored("I need to clean my teeth before bed.", view, model, events)
    assert found.objects[0][0] == "tooth_paste" and "chips_bag" not in dict(found.objects)
    assert events[-1].event == "ranked"


def test_selection_keeps_labels_that_reach_the_best_up_to_the_limit() -> None:
    scored = {"a": (3.0, ["x"]), "b": (3.0, ["y"]), "c": (2.9, []), "d": (1.0, [])}
    settings = InferenceSettings(max_objects=2, join_share=1.0, floor=1.5, abstain_below=0.5)
    assert [o for o, _ in select(scored, list(scored), settings)] == ["a", "b"]
    assert [o for o, _ in select(scored, ["d"], settings)] == ["d"]
    assert select(scored, [], settings) == []


def test_support_from_the_best_label_lets_another_join() -> None:
    scored = {"a": (3.0, ["x"]), "b": (2.0, ["y"]), "c": (2.5, []), "d": (0.5, [])}
    settings = InferenceSettings(max_objects=3, join_share=1.0, floor=1.0, abstain_below=0.5)

    def support(best: str, label: str) -> tuple[float, list[str]]:
        return {"b": (1.2, ["seen with a"]), "d": (2.0, ["a 'doll' like a"])}.get(label, (0.0, []))

    chosen = dict(select(scored, list(scored), settings, support))
    assert list(chosen) == ["a", "b"]
    assert "seen with a" in chosen["b"] and "joins a at 3.00" in chosen["b"]
    assert "rank 1 of 4" in chosen["a"]


def test_the_join_bar_is_never_under_the_floor() -> None:
    scored: Scored = {"a": (0.6, []), "b": (0.6, []), "c": (0.0, [])}
    settings = InferenceSettings(max_objects=3, join_share=1.0, floor=1.0, abstain_below=0.5)
    assert [o for o, _ in select(scored, list(scored), settings)] == ["a"]


def test_labels_seen_together_or_sharing_a_name_word_support_each_other(
        view: PlanningContext) -> None:
    overlap, where = seen_together(view, "plate", "pudding_box")
    assert overlap > 0.8 and where.startswith("living_room")
    assert seen_together(view, "plate", "car_toy")[0] < 0.1
    support = support_in(view, InferenceSettings(cooccurrence_weight=0.5, shared_word_weight=1.5))
    value, why = support("pig_doll", "sheep_doll")
    assert value >= 1.5 and any("'doll' like pig_doll" in w for w in why)
    assert support("apple", "car_toy") == (0.0, [])


def test_a_request_for_a_kind_of_thing_infers_several_with_their_evidence(
        view: PlanningContext) -> None:
    model = ScriptedModel(scores=liking("stuffed", {"pig doll", "sheep doll", "penguin doll"}))
    events: list[PlannerEvent] = []
    found = infer_scored("The baby wants a stuffed animal.", view, model, events)
    assert sorted(o for o, _ in found.objects) == ["penguin_doll", "pig_doll", "sheep_doll"]
    assert all("relevance z" in why for _, why in found.objects)
    assert sum("like " in why for _, why in found.objects) == 2


def test_one_relevant_label_stays_alone(view: PlanningContext) -> None:
    model = ScriptedModel(scores=liking("teeth", {"tooth paste"}))
    found = infer_scored("I need to clean my teeth before bed.", view, model, [])
    assert [o for o, _ in found.objects] == ["tooth_paste"]


def test_a_weak_best_label_is_not_inferred() -> None:
    scored = {"a": (1.2, ["x"]), "b": (0.9, ["y"])}
    strict, lenient = (InferenceSettings(abstain_below=b, abstain_share=2.0) for b in (1.4, 1.0))
    assert select(scored, list(scored), strict) == []
    assert [o for o, _ in select(scored, list(scored), lenient)] == ["a"]


def test_the_bar_is_lower_in_a_home_with_few_labels() -> None:
    settings = InferenceSettings(abstain_below=1.4, abstain_share=1 / 3)
    assert abstain_bar(24, settings) == 1.4
    assert abstain_bar(4, settings) == pytest.approx(3 ** 0.5 / 3)
    assert [o for o, _ in select({"a": (0.7, []), "b": (0.2, []), "c": (0.1, []), "d": (0.0, [])},
                                 ["a", "b"], settings)] == ["a"]


def test_weak_evidence_infers_nothing_and_says_what_to_add(view: PlanningContext) -> None:
    model = ScriptedModel(scores=liking("never said", set()))
    events: list[PlannerEvent] = []
    found = infer_scored("It's a nice day.", view, model, events)
    assert found.objects == [] and found.note is not None
    assert "not sure which object" in found.note and "name the object" in found.note
    assert events[-1].event == "weak evidence"


def test_scoring_failure_falls_back_to_few_shot_generation(view: PlanningContext) -> None:
    def broken(messages: list[Message], options: list[str]) -> list[float]:
        raise ModelError("scoring broke")

    reply = json.dumps({"subtasks": [{"object": "toothpaste", "reason": "teeth"}]})
    planner = GroundedPlanner(model=ScriptedModel([reply], scores=broken))
    d = planner.decompose("I need to clean my teeth before bed.", view)
    assert [s.object for s in d.subtasks] == ["tooth_paste"]
    assert any(e.event == "scoring failed" for e in planner.events)


def test_a_model_that_cannot_score_uses_the_same_gate(view: PlanningContext) -> None:
    model = ScriptedModel([json.dumps({"subtasks": [{"object": "pig doll", "reason": "?"}]})])
    d = GroundedPlanner(model=model).decompose("Bring me my laptop.", view)
    assert d.subtasks == [] and "laptop" in d.notes[0] and model.remaining == 1
    d = GroundedPlanner(model=model).decompose("The baby wants a stuffed animal.", view)
    assert [s.object for s in d.subtasks] == ["pig_doll"] and d.subtasks[0].inferred


def test_neutral_requests_are_scored_once_per_model(view: PlanningContext) -> None:
    from onsite.planning.decompose.relevance import NEUTRAL_REQUESTS, PHRASINGS

    model = ScriptedModel(scores=liking("teeth", {"tooth paste"}))
    infer_scored("I need to clean my teeth before bed.", view, model, [])
    assert model.usage.calls == len(PHRASINGS) * (len(NEUTRAL_REQUESTS) + 1)
    infer_scored("Time to brush my teeth.", view, model, [])
    assert model.usage.calls == len(PHRASINGS) * (len(NEUTRAL_REQUESTS) + 2)


def test_a_first_request_says_which_forms_it_calibrates(view: PlanningContext) -> None:
    model = ScriptedModel(scores=liking("teeth", {"tooth paste"}))
    first: list[PlannerEvent] = []
    infer_scored("I need to clean my teeth before bed.", view, model, first)
    calibrating = [e for e in first if isinstance(e, Calibrating)]
    assert len(calibrating) == 1 and "tooth paste" in calibrating[0].forms
    again: list[PlannerEvent] = []
    infer_scored("Time to brush my teeth.", view, model, again)
    assert not any(e.event == "calibrating" for e in again)
