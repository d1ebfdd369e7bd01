"""The calibration of the planners' estimates: ECE and the per-planner lines of bench fleet."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import pytest

from helpers import tiny_knowledge, tiny_scenario
from onsite.bench.calibration import (
    REPORTED,
    calibration,
    calibration_lines,
    expected_calibration_error,
    predicted_makespan,
)
from onsite.context import planning_view
from onsite.planning.allocate.cost import estimate, start_offset
from onsite.planning.types import Assignment, Subtask


def test_a_calibrated_forecast_has_no_error() -> None:
    p = [0.25] * 4 + [0.75] * 4
    o = [True, False, False, False, True, True, True, False]
    assert expected_calibration_error(p, o) == pytest.approx(0.0)


def test_an_overconfident_forecast_has_its_gap() -> None:
    # 0.9 predicted, half delivered: gap 0.4 on every assignment
    assert expected_calibration_error([0.9] * 4, [True, False, True, False]) == pytest.approx(0.4)


def test_bins_weigh_by_their_share() -> None:
    # bin 0.0-0.1: 0.05 vs 0 (3 of 4 assignments); bin 0.9-1.0: 1.0 vs 1 (1 of 4)
    p, o = [0.05, 0.05, 0.05, 1.0], [False, False, False, True]
    assert expected_calibration_error(p, o) == pytest.approx(0.75 * 0.05)


def test_lengths_must_agree() -> None:
    with pytest.raises(ValueError):
        expected_calibration_error([0.5], [True, False])


def test_per_planner_summary_and_line() -> None:
    rec = [SimpleNamespace(planner="a", predicted=[1.0, 0.0], observed=[True, False],
                           predicted_makespan=100.0, makespan=120.0, success=True),
           SimpleNamespace(planner="a", predicted=[0.5], observed=[False],
                           predicted_makespan=50.0, makespan=60.0, success=False)]
    cal = calibration(rec)["a"]
    assert cal["assignments"] == 3 and cal["completed"] == 1
    assert cal["predicted_success"] == pytest.approx(0.5)
    assert cal["observed_success"] == pytest.approx(1 / 3)
    assert cal["ece"] == pytest.approx(0.5 / 3)
    assert (cal["predicted_makespan"], cal["observed_makespan"]) == (100.0, 120.0)
    line = calibration_lines({"a": cal})[0]
    assert "ECE" in line and "0.167" in line and "100.0 s vs observed 120.0 s" in line


def test_predicted_makespan_prices_what_the_robots_report(tmp_path: Path) -> None:
    """Each robot's start trip plus its subtasks' expected seconds with reported failure rates,
    not the allocation's nominal ones; the latest robot's."""
    ctx = planning_view(tiny_scenario(tmp_path).site, tiny_knowledge())
    r1 = ctx.robots["r1"]
    subtasks = [Subtask(id=f"s{i}", object=o, description=f"get {o}")
                for i, o in enumerate(["apple", "pear"])]
    alloc = {s.id: Assignment(robot="r1", reason="-", expected_cost=1.0) for s in subtasks}
    want = start_offset(r1, REPORTED) + sum(estimate(r1, s.object, REPORTED).cost for s in subtasks)
    assert predicted_makespan(subtasks, alloc, ctx) == pytest.approx(want, abs=1e-3)
    assert predicted_makespan(subtasks, {}, ctx) == 0.0
