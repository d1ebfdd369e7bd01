"""The model's generated lists, grounded to known labels: only known labels ever result."""

from __future__ import annotations

import dataclasses
import math

import pytest

from onsite.bench.ambiguous_compare import ListUse, Rule, infer_row, list_seconds
from onsite.context import PlanningContext, planning_view
from onsite.knowledge_sets import paper_tables
from onsite.language.sentences import Vector
from onsite.planning.decompose.inference import EMBEDDING_SETTINGS
from onsite.planning.decompose.listing import grounded, item_similarity, list_prompt, parse_items, votes
from onsite.scenario import Scenario

# A fixture embedder: "soap" and "sponge" share an axis; every text also has an axis of its
# own, so texts without a shared axis are orthogonal (one registry: vectors are kept per name).
AXES = {"wash": {"soap", "sponge", "body"}, "dry": {"towel", "towels"}}
OWN = 96
_OWN: dict[str, int] = {}


def axis_vector(text: str) -> Vector:
    """Counts of the text's words on each shared axis, then its own axis, as a unit vector."""
    own = [0.0] * OWN
    own[_OWN.setdefault(text, len(_OWN))] = 0.3
    words = set(text.lower().split())
    raw = [float(len(words & axis)) for axis in AXES.values()] + own
    return [x / math.sqrt(sum(y * y for y in raw)) for x in raw]


class AxisEmbedder:
    name = "axes"

    def queries(self, texts: list[str]) -> list[Vector]:
        return list(map(axis_vector, texts))

    passages = queries


@pytest.fixture(scope="module")
def view(house: Scenario) -> PlanningContext:
    return planning_view(house.site, paper_tables())


def test_the_prompt_ends_where_the_list_begins() -> None:
    prompt = list_prompt("  I want to   take a bath. ")
    assert prompt.endswith("Request: I want to take a bath.\nThings to bring:")


def test_items_are_cleaned_and_junk_dropped() -> None:
    text = " the soap, Towels and a rubber duck; 42, soap, x <y>, one two three four five\nRequest: ..."
    assert parse_items(text) == ["soap", "towels", "rubber duck"]


def test_an_item_grounds_by_the_lexicon_or_by_similarity(view: PlanningContext) -> None:
    sims = item_similarity(["towels", "soap", "rubber duck"], view, AxisEmbedder())
    assert sims["towels"]["towel"] == 1.0
    found = grounded(sims, bar=0.9)
    assert found == {"towel": "towels", "body_sponge": "soap"}
    assert set(found) <= set(view.labels)
    assert grounded(sims, bar=1.0) == {"towel": "towels"}


def test_unknown_items_never_become_labels(view: PlanningContext) -> None:
    sims = item_similarity(["rubber duck", "bubble bath"], view, AxisEmbedder())
    assert grounded(sims, bar=0.9) == {}
    assert grounded(item_similarity(["rubber duck"], view, None), bar=0.0) == {}
    assert all(label in view.labels for label in grounded(sims, bar=0.0))


def test_votes_are_the_share_of_lists_naming_a_label(view: PlanningContext) -> None:
    lists = [item_similarity(items, view, None) for items in (["towels"], ["towel", "pudding"], [])]
    shares = {label: (round(share, 3), item) for label, (share, item) in votes(lists, bar=1.0).items()}
    assert shares == {"towel": (0.667, "towels"), "pudding_box": (0.333, "pudding")}


def test_a_rule_lets_only_grounded_labels_join() -> None:
    labels = ["towel", "body_sponge", "cup"]
    row = {"candidates": labels, "lexical": dict.fromkeys(labels, (0.0, False)),
           "lm": {"towel": 2.0, "body_sponge": 1.9, "cup": 1.9}, "fit": dict.fromkeys(labels, 3.0),
           "lists": {"two": [{"seconds": 0.25, "similarity": {
               "soap": {"towel": 0.5, "body_sponge": 0.95, "cup": 0.1},
               "rubber duck": {"towel": 0.2, "body_sponge": 0.3, "cup": 0.4}}}]}}
    support = {a: {b: (0.0, False, 0.0) for b in labels if b != a} for a in labels}
    settings = dataclasses.replace(EMBEDDING_SETTINGS, join_share=0.5)
    only = Rule(gate=True, settings=settings, lists=ListUse(bar=0.9, mode="only", weight=0.2))
    assert infer_row(row, support, only) == ["towel", "body_sponge"]
    assert infer_row(row, support, Rule(gate=True, settings=settings)) == labels
    assert list_seconds(row, only.lists) == 0.25
