"""The makespan allocation: CP-SAT on small cases with a known optimum, skills, thresholds."""

from __future__ import annotations

import itertools
from pathlib import Path
from typing import Any

import pytest

from helpers import knowledge_for, tiny_scenario_dict, write_scenario
from onsite.context import planning_view
from onsite.planning.allocate.cost import Estimate
from onsite.planning.allocate.optimal import (
    Settings,
    allocate_optimal,
    better_of,
    eligible,
    greedy,
    solve,
)
from onsite.planning.events import PlannerEvent
from onsite.planning.types import Assignment, make_subtasks
from onsite.scenario import load_scenario


def _table(costs: dict[str, dict[str, float]]) -> dict[str, dict[str, Estimate]]:
    return {s: {r: Estimate(r, c, 0.9, c) for r, c in row.items()} for s, row in costs.items()}


def _brute_force(costs: dict[str, dict[str, float]]) -> float:
    robots, subtasks = sorted({r for row in costs.values() for r in row}), list(costs)
    best = float("inf")
    for pick in itertools.product(robots, repeat=len(subtasks)):
        load = dict.fromkeys(robots, 0.0)
        for s, r in zip(subtasks, pick, strict=True):
            load[r] += costs[s][r]
        best = min(best, max(load.values()))
    return best


def _makespan(costs: dict[str, dict[str, float]], chosen: dict[str, str]) -> float:
    load: dict[str, float] = {}
    for s, r in chosen.items():
        load[r] = load.get(r, 0.0) + costs[s][r]
    return max(load.values())


def test_cp_sat_finds_the_optimum_greedy_misses() -> None:
    # longest-first greedy puts 5 and 4 apart, then 3+3+3 -> makespan 10; the optimum is 9 (5+4 | 3+3+3)
    sizes = {"a": 5, "b": 4, "c": 3, "d": 3, "e": 3}
    costs = {s: {"r1": float(c), "r2": float(c)} for s, c in sizes.items()}
    table, offset = _table(costs), {"r1": 0.0, "r2": 0.0}
    allowed = eligible(table, 0.3)
    assert _makespan(costs, greedy(table, allowed, offset)) > _brute_force(costs)
    chosen, how = solve(table, allowed, offset, Settings(time_limit=5.0))
    assert how == "optimal" and _makespan(costs, chosen) == _brute_force(costs) == 9.0


def test_robots_that_differ_in_cost() -> None:
    costs = {"a": {"r1": 10.0, "r2": 30.0}, "b": {"r1": 10.0, "r2": 30.0},
             "c": {"r1": 10.0, "r2": 12.0}, "d": {"r1": 50.0, "r2": 15.0}}
    table = _table(costs)
    chosen, _ = solve(table, eligible(table, 0.3), {"r1": 0.0, "r2": 0.0}, Settings(time_limit=5.0))
    assert _makespan(costs, chosen) == _brute_force(costs)


def test_only_robots_likely_enough_unless_none_is() -> None:
    table = {"a": {"r1": Estimate("r1", 1.0, 0.1, 1.0), "r2": Estimate("r2", 50.0, 0.7, 50.0)},
             "b": {"r1": Estimate("r1", 1.0, 0.05, 1.0), "r2": Estimate("r2", 5.0, 0.08, 5.0)}}
    allowed = eligible(table, 0.3)
    assert allowed == {"a": ["r2"], "b": ["r2"]}  # b: nobody is likely, so the likeliest


def _shared(tmp_path: Path, robots: list[dict[str, Any]]) -> Any:
    data = tiny_scenario_dict()
    data["robots"] = robots
    return load_scenario(write_scenario(tmp_path, data))


def test_scouts_get_no_subtask_and_load_is_balanced(tmp_path: Path) -> None:
    sc = _shared(tmp_path, [{"id": "r1", "zone": "A", "start": "a_hall"},
                            {"id": "r2", "zone": "A", "start": "a_hall"},
                            {"id": "eye", "zone": "A", "start": "a_hall",
                             "skills": ["navigation", "object_detection"]}])
    row = {"apple": (0.2, {"a_den": 1.0}), "sponge": (0.2, {"a_den": 1.0}),
           "cup": (0.2, {"a_kitchen": 1.0}), "pear": (0.2, {"a_kitchen": 1.0})}
    places = ["a_hall", "a_kitchen", "a_den"]
    ks = {r: knowledge_for(r, places, row) for r in ("r1", "r2", "eye")}
    ctx = planning_view(sc.site, ks)
    alloc = allocate_optimal(make_subtasks(list(row)), ctx)
    robots = [a.robot for a in alloc.values()]
    assert "eye" not in robots and robots.count("r1") == robots.count("r2") == 2
    assert all(a.expected_cost and a.success_probability for a in alloc.values())


def test_a_faster_robot_takes_more(tmp_path: Path) -> None:
    sc = _shared(tmp_path, [{"id": "r1", "zone": "A", "start": "a_hall", "speed": 2.0},
                            {"id": "r2", "zone": "A", "start": "a_hall", "speed": 0.1}])
    row = {o: (0.2, {"a_den": 1.0}) for o in ("apple", "sponge", "cup")}
    ks = {r: knowledge_for(r, ["a_hall", "a_kitchen", "a_den"], row) for r in ("r1", "r2")}
    alloc = allocate_optimal(make_subtasks(list(row)), planning_view(sc.site, ks))
    assert [a.robot for a in alloc.values()].count("r1") == 3


@pytest.mark.parametrize("robots", [[], [{"id": "eye", "zone": "A", "start": "a_hall",
                                          "skills": ["navigation", "object_detection"]}]])
def test_no_robot_able_to_retrieve_gives_no_allocation(tmp_path: Path,
                                                       robots: list[dict[str, Any]]) -> None:
    sc = _shared(tmp_path, robots or [{"id": "r1", "zone": "A", "start": "a_hall"}])
    ks = {r: knowledge_for(r, ["a_hall"], {}) for r in sc.robots}
    ctx = planning_view(sc.site, ks)
    if not robots:
        ctx = ctx.without("r1")
    assert allocate_optimal(make_subtasks(["apple"]), ctx) == {}


def test_the_cost_check_overrides_a_lopsided_proposal(tmp_path: Path) -> None:
    from onsite.planning.allocate.optimal import check_costs
    from onsite.planning.types import Assignment

    sc = _shared(tmp_path, [{"id": "r1", "zone": "A", "start": "a_hall"},
                            {"id": "r2", "zone": "A", "start": "a_hall"}])
    row = {o: (0.2, {"a_den": 1.0}) for o in ("apple", "sponge", "cup", "pear")}
    ks = {r: knowledge_for(r, ["a_hall", "a_kitchen", "a_den"], row) for r in ("r1", "r2")}
    ctx, subtasks = planning_view(sc.site, ks), make_subtasks(list(row))
    events: list[PlannerEvent] = []
    lopsided = {st.id: Assignment(robot="r1", reason="model") for st in subtasks}
    checked = check_costs(lopsided, subtasks, ctx, events)
    assert sorted(a.robot for a in checked.values()) == ["r1", "r1", "r2", "r2"]
    assert events and events[0].event == "override: makespan"
    even = {st.id: Assignment(robot=("r1", "r2")[i % 2], reason="model")
            for i, st in enumerate(subtasks)}
    assert check_costs(even, subtasks, ctx, []) == even


def test_an_unproven_plan_gives_way_to_the_defaults_when_that_is_expected_better() -> None:
    """Without a proof of optimality, the default planner's allocation is kept when its expected
    makespan is lower, and the reason says so; a proven or better plan stands."""
    costs = {"a": {"r1": 5.0, "r2": 5.0}, "b": {"r1": 5.0, "r2": 5.0}}
    table, offset = _table(costs), {"r1": 0.0, "r2": 0.0}
    lopsided, spread = {"a": "r1", "b": "r1"}, {"a": "r1", "b": "r2"}
    default = {s: Assignment(robot=r, reason="grounded") for s, r in spread.items()}
    kept, how = better_of(lopsided, "feasible", default, table, offset)
    assert kept == spread and how == ("the default's allocation, kept: expected makespan 5 s, "
                                      "below the solver's best within its time limit (feasible, "
                                      "10 s)")
    worse = {s: Assignment(robot="r1", reason="grounded") for s in costs}
    assert better_of(spread, "greedy", worse, table, offset) == (spread, "greedy")
