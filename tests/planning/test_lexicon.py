"""Decomposition by the lexicon: labels, aliases, plurals, case, punctuation, lists."""

from __future__ import annotations

import pytest

from onsite.planning.decompose.lexicon import Lexicon, decompose_by_lexicon, plural
from onsite.planning.types import DecompositionStatus
from onsite.scenario import load_scenario


@pytest.fixture(scope="module")
def lexicon() -> Lexicon:
    return Lexicon({o.id: o.aliases for o in load_scenario("paper_house").objects.values()})


@pytest.mark.parametrize(("text", "expected"), [
    ("Could you please find an apple and a banana?", ["apple", "banana"]),
    ("I need you to locate penguin doll.", ["penguin_doll"]),
    ("Bring me the Toothpaste, the grapes, and the bag of chips!", ["tooth_paste", "muscat",
                                                                    "chips_bag"]),
    ("look for BANANAS", ["banana"]),
    ("search for the car toy and the toy car", ["car_toy"]),
    ("find pitcher_base", ["pitcher_base"]),
    ("the cracker box's lid and crackers", ["cracker_box"]),
    ("bring the fruit juice", ["fruits_juice"]),
    ("get me some medicine and slippers", ["treatments", "bath_slipper"]),
])
def test_finds_objects_in_order(lexicon: Lexicon, text: str, expected: list[str]) -> None:
    assert lexicon.find(text) == expected


def test_no_known_object_is_a_result_not_an_error(lexicon: Lexicon) -> None:
    d = decompose_by_lexicon("Please water the plants", lexicon)
    assert d.status is DecompositionStatus.NO_KNOWN_OBJECTS
    assert d.subtasks == [] and "names no known object" in d.notes[0]


def test_one_subtask_per_object(lexicon: Lexicon) -> None:
    d = decompose_by_lexicon("find an apple and a banana", lexicon)
    assert [(s.id, s.object) for s in d.subtasks] == [("s1", "apple"), ("s2", "banana")]


def test_plural_rules() -> None:
    assert [plural(w) for w in ["cup", "box", "berry", "toy", "glass"]] == [
        "cups", "boxes", "berries", "toys", "glasses"]


def test_resolve(lexicon: Lexicon) -> None:
    assert lexicon.resolve("Tooth Paste") == "tooth_paste"
    assert lexicon.resolve("lamp") is None
