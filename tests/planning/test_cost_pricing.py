"""Expected seconds priced with what the robot reports: expected tries, real miss rate, run's clock."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import pytest

from helpers import knowledge_for, tiny_knowledge, tiny_scenario
from onsite.context import RobotView, planning_view
from onsite.core.skills import Skill
from onsite.planning.allocate.cost import CostModel, estimate, expected_tries, in_run_clock
from onsite.planning.types import Assignment

REPORTED = CostModel(reported=True)


def test_expected_tries_sum_the_chances_each_retry_happens() -> None:
    assert expected_tries(0.0, 3) == 1.0
    assert expected_tries(0.5, 3) == pytest.approx(1 + 0.5 + 0.25)
    assert expected_tries(0.3, 2) == pytest.approx(1.3)
    assert expected_tries(1.0, 4) == 4.0  # a skill that always fails is tried every time
    assert expected_tries(0.2, 0) == 1.0  # at least one call


def _sure(tmp_path: Path, failure: float) -> RobotView:
    """r1 knowing the apple is in the kitchen, every skill failing with ``failure``."""
    r1 = planning_view(tiny_scenario(tmp_path).site, tiny_knowledge()).robots["r1"]
    return replace(r1, failure={s: failure for s in Skill}, knowledge=knowledge_for(
        "r1", ["a_hall", "a_kitchen", "a_den"], {"apple": (0.2, {"a_kitchen": 1.0})}))


def test_failures_price_their_retries(tmp_path: Path) -> None:
    fine, flaky = _sure(tmp_path, 0.0), _sure(tmp_path, 0.3)
    assert estimate(flaky, "apple", REPORTED).cost > estimate(fine, "apple", REPORTED).cost
    # nominal pricing (the planners' ranking) ignores the reported rates
    assert estimate(flaky, "apple", CostModel()).cost == estimate(fine, "apple", CostModel()).cost


def test_a_robot_whose_detector_never_misses_is_priced_without_misses(tmp_path: Path) -> None:
    """Reported rates all 0: the nominal pricing with no miss, not its 20% per look."""
    view = replace(_sure(tmp_path, 0.0), knowledge=knowledge_for(
        "r1", ["a_hall", "a_kitchen", "a_den"], {"apple": (0.2, {"a_kitchen": 0.5, "a_den": 0.5})}))
    reported = estimate(view, "apple", REPORTED)
    assert reported == estimate(view, "apple", CostModel(miss_rate=0.0))
    assert reported != estimate(view, "apple", CostModel())


def test_one_sure_place_costs_exactly_its_calls(tmp_path: Path) -> None:
    """Object surely in the kitchen: drive there and look; when found (detection within its
    tries), pick, drive back and place; every call times its expected tries."""
    view, f, m = _sure(tmp_path, 0.5), 0.5, REPORTED
    t = {s: expected_tries(f, m.tries[s]) for s in Skill}
    go, back = view.map.distance("a_hall", "a_kitchen"), view.map.distance("a_kitchen", "a_hall")
    drive = t[Skill.NAVIGATION] / m.speed_of(view)
    search = (m.seconds(Skill.NAVIGATION) * t[Skill.NAVIGATION] + go * drive
              + m.seconds(Skill.OBJECT_DETECTION) * t[Skill.OBJECT_DETECTION])
    finish = (m.seconds(Skill.PICK) * t[Skill.PICK] + m.seconds(Skill.NAVIGATION) * t[Skill.NAVIGATION]
              + back * drive + m.seconds(Skill.PLACE) * t[Skill.PLACE])
    found = 1 - f ** m.tries[Skill.OBJECT_DETECTION]
    e = estimate(view, "apple", m, here="a_hall", order=["a_kitchen"], prior=1.0,
                 belief={"a_kitchen": 1.0})
    assert e.cost == pytest.approx(search + found * finish, abs=1e-3)


def test_expected_seconds_convert_to_the_run_clock() -> None:
    alloc = {"s1": Assignment(robot="r1", reason="expected makespan minimised: 58 s at success "
                              "0.83; 1.5 s more", expected_cost=58.3),
             "s2": Assignment(robot="r2", reason="y", expected_cost=40.0),
             "s3": Assignment(robot="r1", reason="z"),
             "s4": Assignment(robot="r3", reason="w", expected_cost=10.0)}
    out = in_run_clock(alloc, {"r1": 0.1, "r2": 1.0})
    assert out["s1"].expected_cost == pytest.approx(5.83)
    assert out["s2"].expected_cost == 40.0
    assert out["s3"].expected_cost is None
    assert out["s4"].expected_cost == 10.0  # no time scale known: left as it was
    assert out["s1"].reason == "expected makespan minimised: 5.8 s at success 0.83; 0.15 s more"
    assert out["s2"].reason == "y" and alloc["s1"].expected_cost == 58.3
