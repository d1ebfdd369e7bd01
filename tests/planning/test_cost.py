"""Expected cost from a robot's own knowledge: travel, search weighted by P(place), capacity."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from helpers import knowledge_for, tiny_knowledge, tiny_scenario, tiny_scenario_dict, write_scenario
from onsite.context import RobotView, planning_view
from onsite.core.skills import Skill
from onsite.planning.allocate.cost import CostModel, estimate
from onsite.scenario import load_scenario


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


def _with_sessions(view: RobotView, sessions: int, objects: dict[str, tuple[float, dict[str, float]]],
                   ) -> RobotView:
    k = knowledge_for(view.id, ["a_hall", "a_kitchen", "a_den"], objects)
    return replace(view, knowledge=k.model_copy(update={"source": {"observations": sessions}}))


def test_a_certain_object_is_likelier_than_an_uncertain_one(tmp_path: Path) -> None:
    """Seen in many sessions (marginal 0.3 of 100) vs in about one (0.01 of 100)."""
    r1 = planning_view(tiny_scenario(tmp_path).site, tiny_knowledge()).robots["r1"]
    view = _with_sessions(r1, 100, {"apple": (0.3, {"a_kitchen": 1.0}),
                                    "pear": (0.01, {"a_den": 1.0})})
    model = CostModel()
    certain, uncertain = estimate(view, "apple", model), estimate(view, "pear", model)
    assert certain.success > uncertain.success + 0.04
    assert uncertain.success > 0.5


def test_success_counts_only_the_places_searched(tmp_path: Path) -> None:
    r1 = planning_view(tiny_scenario(tmp_path).site, tiny_knowledge()).robots["r1"]
    view = _with_sessions(r1, 100, {"apple": (0.3, {"a_kitchen": 0.6, "a_den": 0.4})})
    everywhere = estimate(view, "apple", CostModel()).success
    kitchen_only = estimate(view, "apple", CostModel(), order=["a_kitchen"]).success
    assert kitchen_only == pytest.approx(0.6 * everywhere, abs=1e-3)


def test_success_uses_the_robots_reported_reliability(tmp_path: Path) -> None:
    r1 = planning_view(tiny_scenario(tmp_path).site, tiny_knowledge()).robots["r1"]
    view = _with_sessions(r1, 100, {"apple": (0.3, {"a_kitchen": 1.0})})
    perfect = replace(view, failure=dict.fromkeys(Skill, 0.0))
    flaky = replace(view, failure=dict.fromkeys(Skill, 0.5))
    model = CostModel()
    assert estimate(perfect, "apple", model).success == pytest.approx(1.0, abs=1e-3)
    # navigation twice (there and back), detection with 2 tries, pick and place with 3
    assert estimate(flaky, "apple", model).success == pytest.approx(
        (1 - 0.5 ** 3) ** 4 * (1 - 0.5 ** 2), abs=1e-3)
    assert estimate(view, "apple", model).success < estimate(perfect, "apple", model).success


def test_an_unseen_object_after_many_looks_is_very_unlikely(tmp_path: Path) -> None:
    r1 = planning_view(tiny_scenario(tmp_path).site, tiny_knowledge()).robots["r1"]
    few = _with_sessions(r1, 3, {"apple": (0.3, {"a_kitchen": 1.0})})
    many = _with_sessions(r1, 300, {"apple": (0.3, {"a_kitchen": 1.0})})
    model = CostModel()
    assert estimate(many, "pear", model).success < 0.001 < estimate(few, "pear", model).success


def test_simulated_robots_report_the_simulators_failure_rates_unless_they_state_their_own(
        tmp_path: Path) -> None:
    data = tiny_scenario_dict()
    data["simulator"] = {"failure": {"pick": 0.3}}
    data["robots"][1]["failure"] = {"pick": 0.05}
    sc = load_scenario(write_scenario(tmp_path, data))
    site = sc.reported_site()
    assert site.robots["r1"].failure == {s: (0.3 if s is Skill.PICK else 0.0) for s in Skill}
    assert site.robots["r2"].failure == {Skill.PICK: 0.05}
    assert sc.site.robots["r1"].failure is None  # the site as written says nothing
