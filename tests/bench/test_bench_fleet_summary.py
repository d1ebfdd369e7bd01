"""The fleet benchmark's summary: makespan over the oracle's per planner over all scenarios, and
how often another planner did better on the same task."""

from __future__ import annotations

import pytest

from onsite.bench.fleet import FleetRecord, fleet_rows, summarize_fleet


def _record(scenario: str, planner: str, task: str, makespan: float,
            success: bool = True) -> FleetRecord:
    return FleetRecord(scenario=scenario, robots=2 if scenario == "a" else 8, planner=planner,
                       task=task, objects=4, success=success, delivered=4 if success else 3,
                       makespan=makespan, travel=1.0, skill_calls=10, planning_seconds=0.1)


RECORDS = [
    _record("a", "oracle", "f1", 100.0), _record("a", "default", "f1", 110.0),
    _record("a", "optimal", "f1", 105.0),
    _record("a", "oracle", "f2", 50.0), _record("a", "default", "f2", 50.0),
    _record("a", "optimal", "f2", 60.0),
    _record("b", "oracle", "f1", 80.0), _record("b", "default", "f1", 70.0, success=False),
    _record("b", "optimal", "f1", 120.0),
]


def test_another_planner_doing_better_on_a_task_is_counted() -> None:
    summary = summarize_fleet(RECORDS)
    assert summary["a/optimal"]["beaten"] == 1  # f2: 60 s against 50 s
    assert summary["a/default"]["beaten"] == 1  # f1: 110 s against 105 s
    assert summary["b/optimal"]["beaten"] == 0  # the default did not deliver everything
    assert summary["b/default"]["beaten"] == 1


def test_every_planner_has_a_row_over_all_scenarios() -> None:
    summary = summarize_fleet(RECORDS)
    mine = summary["all/optimal"]
    assert mine["tasks"] == 3 and mine["robots"] == "2-8" and mine["beaten"] == 1
    ratios = mine["makespan_vs_oracle"]
    assert isinstance(ratios, list)
    assert ratios[0] == pytest.approx((1.05 + 1.2 + 1.5) / 3)
    headers, body = fleet_rows(summary)
    rows = {row[0]: dict(zip(headers, row, strict=True)) for row in body}
    assert rows["all/optimal"]["beaten"] == "1" and rows["all/oracle"]["beaten"] == "-"
