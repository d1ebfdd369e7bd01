"""Expected cost from a robot's own knowledge: travel, search weighted by P(place), capacity."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from helpers import knowledge_for, tiny_knowledge, tiny_scenario
from onsite.context import planning_view
from onsite.planning.allocate.cost import CostModel, estimate


def test_a_likely_near_place_costs_less_than_a_far_one(tmp_path: Path) -> None:
    ctx = planning_view(tiny_scenario(tmp_path).site, tiny_knowledge())
    r1 = ctx.robots["r1"]
    near = replace(r1, knowledge=knowledge_for("r1", ["a_hall", "a_kitchen", "a_den"],
                                               {"apple": (0.2, {"a_kitchen": 1.0})}))
    far = replace(r1, knowledge=knowledge_for("r1", ["a_hall", "a_kitchen", "a_den"],
                                              {"apple": (0.2, {"a_den": 1.0})}))
    model = CostModel()
    assert estimate(near, "apple", model).cost < estimate(far, "apple", model).cost
    assert estimate(near, "apple", model).success == estimate(far, "apple", model).success


def test_an_unseen_object_is_unlikely_but_not_free(tmp_path: Path) -> None:
    ctx = planning_view(tiny_scenario(tmp_path).site, tiny_knowledge())
    seen = estimate(ctx.robots["r1"], "apple", CostModel())
    unseen = estimate(ctx.robots["r1"], "pear", CostModel())
    assert unseen.success < 0.2 < seen.success
    assert unseen.cost > 0


def test_speed_and_capacity_lower_the_cost(tmp_path: Path) -> None:
    ctx = planning_view(tiny_scenario(tmp_path).site, tiny_knowledge())
    r1, model = ctx.robots["r1"], CostModel()
    base = estimate(r1, "apple", model)
    assert estimate(replace(r1, speed=2.0), "apple", model).cost < base.cost
    assert estimate(replace(r1, capacity=2), "apple", model).cost < base.cost
