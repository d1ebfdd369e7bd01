"""The side-by-side comparison of everyday-request scorers: the second guess, the names'
similarity, the joins they allow, and the ceiling of any set rule."""

from __future__ import annotations

import dataclasses
import math

import pytest

from onsite.bench.ambiguous_compare import Row, Rule, ceiling, infer_row, second_guess
from onsite.context import PlanningContext, planning_view
from onsite.knowledge_sets import paper_tables
from onsite.language import ScriptedModel
from onsite.language.sentences import Vector
from onsite.language.types import Message
from onsite.planning.decompose.fit import label_similarity
from onsite.planning.decompose.selection import DEFAULT_SETTINGS
from onsite.scenario import Scenario

TOPICS = [{"car", "truck", "airplane", "toy"}, {"cup", "juice", "fruits", "pitcher"},
          {"towel", "sponge", "bath", "slipper"}]


class Topics:
    """A fixture embedder: a text's unit vector counts its words in each topic."""

    name = "compare-topics"

    def _vector(self, text: str) -> Vector:
        words = set(text.lower().split())
        raw = [float(len(words & t)) for t in TOPICS] + [0.3]
        norm = math.sqrt(sum(x * x for x in raw))
        return [x / norm for x in raw]

    def queries(self, texts: list[str]) -> list[Vector]:
        return [self._vector(t) for t in texts]

    def passages(self, texts: list[str]) -> list[Vector]:
        return [self._vector(t) for t in texts]


@pytest.fixture(scope="module")
def view(house: Scenario) -> PlanningContext:
    return planning_view(house.site, paper_tables())


def test_names_of_one_kind_are_the_closest(view: PlanningContext) -> None:
    close = label_similarity(view, Topics())
    assert max(close["car_toy"], key=lambda b: close["car_toy"][b]) in {"truck_toy", "airplane_toy"}
    assert close["cup"]["fruits_juice"] > close["cup"]["towel"]
    values = [v for row in close.values() for v in row.values()]
    assert abs(sum(values) / len(values)) < 1e-9


def test_the_second_guess_is_scored_after_the_best_label(view: PlanningContext) -> None:
    def scores(messages: list[Message], options: list[str]) -> list[float]:
        after = "water" in messages[0]["content"] and "juice and the" in messages[-1]["content"]
        return [(4.0 if after and o.strip() == "cup" else 0.0) + 0.1 * (i % 3)
                for i, o in enumerate(options)]

    guess = second_guess("I want water.", "fruits_juice", view, ScriptedModel(scores=scores))
    assert "fruits_juice" not in guess
    assert max(guess, key=lambda lb: guess[lb]) == "cup"


def row(lm: dict[str, float], acceptable: list[str], **extra: object) -> Row:
    labels = ["juice", "cup", "towel", "plate"]
    return {"candidates": labels, "lexical": {lb: (0.0, False) for lb in labels}, "lm": lm,
            "fit": dict.fromkeys(labels, 2.0), "acceptable": acceptable, **extra}


SUPPORT = {a: {b: (0.0, False, 0.0) for b in ["juice", "cup", "towel", "plate"] if b != a}
           for a in ["juice", "cup", "towel", "plate"]}
RULE = Rule(gate=True, settings=dataclasses.replace(DEFAULT_SETTINGS, join_share=0.8, floor=1.5,
                                                   abstain_below=0.5, fit_bar=1.5))


def test_the_second_guess_lets_a_label_join_only_after_its_own_best() -> None:
    lm = {"juice": 3.0, "cup": 1.5, "towel": 0.5, "plate": 0.0}
    guessed = row(lm, ["juice", "cup"], second_best="juice", second={"cup": 2.0, "towel": -1.0})
    with_guess = dataclasses.replace(RULE, second=0.5)
    assert infer_row(guessed, SUPPORT, RULE) == ["juice"]
    assert infer_row(guessed, SUPPORT, with_guess) == ["juice", "cup"]
    other_best = {**guessed, "second_best": "towel"}
    assert infer_row(other_best, SUPPORT, with_guess) == ["juice"]


def test_the_ceiling_joins_only_acceptable_labels_among_the_first() -> None:
    lm = {"juice": 3.0, "towel": 2.0, "cup": 1.0, "plate": 0.5}
    right = row(lm, ["juice", "cup", "plate"])
    wrong_best = row(lm, ["cup"])
    assert ceiling([right], RULE, 2)["recall"] == pytest.approx(1 / 3)
    top3 = ceiling([right, wrong_best], RULE, 3)
    assert top3["acceptable"] == 0.5 and top3["recall"] == pytest.approx((2 / 3 + 1) / 2)
    assert ceiling([wrong_best], RULE, 2)["recall"] == 0
    assert ceiling([right], RULE, 4)["objects"] == 3
