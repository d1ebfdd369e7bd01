"""Plans that adapt during a run: hand-over when not found, idle robots take queued work,
scouts' sightings, and the switch that keeps the paper's planners as they were."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any

from helpers import knowledge_for, tiny_scenario_dict, write_scenario
from onsite.context import PlanningContext, planning_view
from onsite.core.tasks import Subtask
from onsite.pipeline import RunResult, run_simulated
from onsite.planning import Allocation, Assignment, Planner, ScoutSequencer
from onsite.planning.planners.registry import make_planner
from onsite.scenario import Scenario, load_scenario

PLACES = ["a_hall", "a_kitchen", "a_den"]
SCOUT = {"id": "eye", "zone": "A", "start": "a_hall", "skills": ["navigation", "object_detection"]}


def _shared(tmp_path: Path, *extra: dict[str, Any], objects: list[dict[str, str]] | None = None
            ) -> Scenario:
    """Zone A shared by r1 and r2 (and any extra robots)."""
    data = tiny_scenario_dict()
    data["robots"] = [{"id": "r1", "zone": "A", "start": "a_hall"},
                      {"id": "r2", "zone": "A", "start": "a_hall"}, *extra]
    if objects is not None:
        data["objects"] = objects
    return load_scenario(write_scenario(tmp_path, data))


def _run(sc: Scenario, rows: dict[str, dict[str, tuple[float, dict[str, float]]]], text: str,
         planner: str = "optimal", adapt: bool | None = None) -> RunResult:
    ks = {r: knowledge_for(r, PLACES, rows.get(r, {})) for r in sc.robots}
    return run_simulated(text, sc, ks, make_planner(planner), adapt=adapt)


def test_not_found_moves_to_the_robot_likely_to_find_it(tmp_path: Path) -> None:
    sc = _shared(tmp_path)  # the apple is in a_den
    rows = {"r1": {"apple": (0.3, {"a_kitchen": 1.0})}, "r2": {"apple": (0.3, {"a_den": 1.0})}}
    result = _run(sc, rows, "bring the apple", planner="grounded", adapt=True)
    assert result.allocation["s1"].robot == "r1"  # first of equals, by its own (wrong) knowledge
    moved = [m for m in result.reallocations if m.subtask == "s1"]
    assert moved and moved[0].from_robot == "r1" and moved[0].to == "r2"
    assert "not found" in moved[0].reason
    assert result.success and result.results[0].robot == "r2"


def test_not_found_anywhere_ends_not_found(tmp_path: Path) -> None:
    sc = _shared(tmp_path, objects=[{"id": "apple", "room": "b_bed"}])  # nobody can reach it
    rows = {"r1": {"apple": (0.3, {"a_kitchen": 1.0})}}
    result = _run(sc, rows, "bring the apple")
    assert not result.success
    assert "not found" in (result.results[0].reason or "")


def test_an_idle_robot_takes_queued_work(tmp_path: Path) -> None:
    sc = _shared(tmp_path, objects=[{"id": o, "room": "a_den"} for o in ("apple", "sponge", "cup")])
    row = {o: (0.3, {"a_den": 1.0}) for o in ("apple", "sponge", "cup")}
    rows = {"r1": row, "r2": {o: (0.1, p) for o, (_, p) in row.items()}}
    text = "bring the apple, the sponge and the cup"
    fixed = _run(sc, rows, text, planner="grounded", adapt=False)
    adaptive = _run(sc, rows, text, planner="grounded", adapt=True)
    assert {a.robot for a in fixed.allocation.values()} == {"r1"}  # the paper's rule: all to r1
    assert not fixed.robots["r2"].steps
    taken = [m for m in adaptive.reallocations if m.to == "r2"]
    assert taken and all("idle" in m.reason for m in taken)
    assert adaptive.success and adaptive.makespan < fixed.makespan


def test_a_scouts_sighting_is_fetched(tmp_path: Path) -> None:
    rows = {"r1": {"apple": (0.3, {"a_kitchen": 0.8, "a_hall": 0.2})},
            "r2": {"apple": (0.3, {"a_kitchen": 0.8, "a_hall": 0.2})},
            "eye": {"apple": (0.3, {"a_den": 1.0})}}
    alone = _run(_shared(tmp_path), rows, "bring the apple")
    helped = _run(_shared(tmp_path, SCOUT), rows, "bring the apple")
    assert helped.success and alone.success
    assert any(s.skill == "object_detection" and s.outcome == "succeeded"
               for s in helped.robots["eye"].steps)
    assert helped.results[0].robot != "eye"
    assert helped.makespan < alone.makespan


def test_adaptation_is_off_for_the_papers_planners_by_default(tmp_path: Path) -> None:
    sc = _shared(tmp_path)
    rows = {"r1": {"apple": (0.3, {"a_kitchen": 1.0})}, "r2": {"apple": (0.1, {"a_den": 1.0})}}
    result = _run(sc, rows, "bring the apple", planner="grounded")
    assert not result.reallocations  # grounded keeps the subtask on r1, as in the paper
    assert result.results[0].robot == "r1"


def test_an_object_nobody_has_seen_is_looked_for_zone_after_zone(tmp_path: Path) -> None:
    data = tiny_scenario_dict()
    data["robots"][1]["speed"] = 0.1  # r2 is slow, so r1 is tried first
    data["objects"].append({"id": "pear", "room": "b_bed"})
    sc = load_scenario(write_scenario(tmp_path, data))
    ks = {"r1": knowledge_for("r1", PLACES, {}), "r2": knowledge_for("r2", ["b_hall", "b_bath", "b_bed"], {})}
    result = run_simulated("bring the pear", sc, ks, make_planner("optimal"))
    assert result.allocation["s1"].robot == "r1"
    assert [(m.from_robot, m.to) for m in result.reallocations] == [("r1", "r2")]
    assert result.success and result.results[0].robot == "r2"


@dataclass
class AllToFirst(Planner):
    """A planner of one's own: every subtask to r1, adapting as the base does."""

    name: str = "all_to_first"

    def allocate(self, subtasks: list[Subtask], ctx: PlanningContext) -> Allocation:
        return {st.id: Assignment(robot="r1", reason="r1 first") for st in subtasks}


def test_a_planner_of_ones_own_adapts_when_asked(tmp_path: Path) -> None:
    sc = _shared(tmp_path)  # the apple is in a_den, where only r2 expects it
    rows = {"r1": {"apple": (0.3, {"a_kitchen": 1.0})}, "r2": {"apple": (0.3, {"a_den": 1.0})}}
    ks = {r: knowledge_for(r, PLACES, rows.get(r, {})) for r in sc.robots}
    fixed = run_simulated("bring the apple", sc, ks, AllToFirst(), adapt=False)
    adaptive = run_simulated("bring the apple", sc, ks, AllToFirst(), adapt=True)
    assert not fixed.reallocations and fixed.results[0].robot == "r1"
    assert [(m.from_robot, m.to) for m in adaptive.reallocations] == [("r1", "r2")]
    assert adaptive.success and adaptive.results[0].robot == "r2"


def test_a_scout_looks_for_every_subtask_even_one_nobody_took(tmp_path: Path) -> None:
    sc = _shared(tmp_path, SCOUT)
    ks = {r: knowledge_for(r, PLACES, {}) for r in sc.robots}
    ctx = planning_view(sc.site, ks)
    planner = make_planner("grounded")
    decomposition = planner.decompose("bring the apple and the sponge", ctx)
    first = decomposition.subtasks[0]
    execution = planner.execution(ctx, decomposition, {first.id: Assignment(robot="r1", reason="")},
                                  adapt=True)
    assert [st.id for st in execution.sequencers["r1"].unfinished()] == [first.id]
    assert not execution.sequencers["r2"].unfinished()
    scout = execution.sequencers["eye"]
    assert isinstance(scout, ScoutSequencer)
    assert [st.object for st in scout._wanted] == ["apple", "sponge"]
