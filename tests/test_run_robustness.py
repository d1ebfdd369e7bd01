"""Runs that must end with a report, never a crash: no robot left, dead models, odd maps."""

from __future__ import annotations

import json
import subprocess
import sys
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

import yaml

from onsite.context import PlanningContext
from onsite.core.tasks import Subtask, SubtaskStatus
from onsite.errors import UsageError
from onsite.knowledge_sets import paper_tables
from onsite.language import ScriptedModel
from onsite.maps import ZoneMap
from onsite.pipeline import run_simulated
from onsite.planning import Allocation
from onsite.planning.planners.grounded import GroundedPlanner
from onsite.planning.planners.registry import make_planner
from onsite.scenario import load_scenario
from onsite.sim.faults import parse_fault

FOUR = "Find the apple, the orange, the banana and the cup"


def _paper_house(tmp_path: Path, **changes: Any) -> Path:
    raw = yaml.safe_load((resources.files("onsite") / "scenarios" / "paper_house.yaml").read_text())
    for key, value in changes.items():
        raw[key] = value
    path = tmp_path / "house.yaml"
    path.write_text(yaml.safe_dump(raw))
    return path


def test_every_robot_halted_still_reports_every_subtask() -> None:
    sc = load_scenario("paper_house")
    faults = [parse_fault(f"{r}:halt-at-step:1", list(sc.robots)) for r in sc.robots]
    for name in ("grounded", "random"):
        r = run_simulated(FOUR, sc, paper_tables(), make_planner(name), faults=faults)
        assert [res.object for res in r.results] == ["apple", "orange", "banana", "cup"], name
        assert all(res.status is SubtaskStatus.FAILED and res.reason for res in r.results)
        assert sorted(r.halted) == ["robot1", "robot2"] and not r.success
        assert r.undelivered == ["apple", "orange", "banana", "cup"]


def test_every_robot_halted_through_the_cli_prints_json() -> None:
    args = [sys.executable, "-m", "onsite", "run", FOUR, "--planner", "grounded", "--json",
            "--knowledge", "paper_tables", "--fault", "robot1:halt-at-step:1",
            "--fault", "robot2:halt-at-step:1"]
    p = subprocess.run(args, capture_output=True, text=True, timeout=120,
                       env={**__import__("os").environ, "ONSITE_MODEL": "scripted"})
    assert p.returncode == 1, p.stderr  # nothing delivered: the run failed
    out = json.loads(p.stdout)
    assert len(out["results"]) == 4 and all(r["status"] == "failed" for r in out["results"])


def test_no_robot_that_can_pick_ends_with_a_reason(tmp_path: Path) -> None:
    raw = yaml.safe_load(_paper_house(tmp_path).read_text())
    for robot in raw["robots"]:
        robot["skills"] = ["navigation", "object_detection"]
    path = tmp_path / "scouts.yaml"
    path.write_text(yaml.safe_dump(raw))
    r = run_simulated("find the apple", load_scenario(path), paper_tables(), make_planner("grounded"))
    assert r.results[0].status is SubtaskStatus.FAILED
    assert "no robot can act" in (r.results[0].reason or "") and r.notes


def test_a_dead_model_server_does_not_lose_a_detected_object(tmp_path: Path) -> None:
    """The paper planner's grounded fallback keeps a place where the object was seen."""
    raw = yaml.safe_load(_paper_house(tmp_path).read_text())
    raw["simulator"]["failure"]["pick"] = 0.6
    path = tmp_path / "clumsy.yaml"
    path.write_text(yaml.safe_dump(raw))
    sc = load_scenario(path)
    picks_failed = 0
    for seed in range(6):
        g = run_simulated("find the apple", sc, paper_tables(), make_planner("grounded"), seed=seed)
        q = run_simulated("find the apple", sc, paper_tables(),
                          make_planner("paper", seed=seed, model=ScriptedModel([])), seed=seed)
        assert q.success == g.success, seed
        picks_failed += sum(s.skill == "pick" and s.outcome == "failed"
                            for t in q.robots.values() for s in t.steps)
    assert picks_failed >= 2


def test_a_door_between_rooms_with_the_same_centre_is_kept() -> None:
    zone = ZoneMap({"a": (0.0, 0.0), "b": (0.0, 0.0), "c": (3.0, 4.0)}, [("a", "b"), ("b", "c")])
    assert zone.distance("a", "b") == 0.0 and zone.distance("a", "c") == 5.0
    assert zone.distance("c", "a") == 5.0


def test_a_blocked_gather_room_is_reported_as_blocked_not_as_not_found() -> None:
    sc = load_scenario("paper_house")
    gather = sc.zone_of("robot1").gather
    fault = parse_fault(f"robot1:block:{gather}", list(sc.robots))
    r = run_simulated("find the apple", sc, paper_tables(), make_planner("grounded"), faults=[fault])
    reason = r.results[0].reason or ""
    assert r.results[0].status is SubtaskStatus.FAILED
    assert "blocked" in reason and "not found" not in reason


@dataclass
class _FailsToReallocate(GroundedPlanner):
    """Allocates once, then raises what a planner raises when its model cannot be loaded."""

    allocations: int = 0

    def allocate(self, subtasks: list[Subtask], ctx: PlanningContext) -> Allocation:
        self.allocations += 1
        if self.allocations > 1:
            raise UsageError("the embedded model is not installed", param="model")
        return super().allocate(subtasks, ctx)


def test_a_planner_that_cannot_reallocate_mid_run_does_not_end_the_run() -> None:
    sc = load_scenario("paper_house")
    planner = _FailsToReallocate()
    r = run_simulated("Could you please find an apple and a banana?", sc, paper_tables(), planner,
                      faults=[parse_fault("robot1:halt-at-step:1", list(sc.robots))])
    assert planner.allocations == 2 and r.halted == ["robot1"]
    assert [e.to for e in r.reallocations] == ["robot2"]  # handed over all the same
    assert any(n.startswith("reallocation by the robots' knowledge alone: grounded could not "
                            "reallocate (the embedded model is not installed)") for n in r.notes)


def test_a_subtask_nobody_could_take_over_stays_with_the_robot_that_halted() -> None:
    sc = load_scenario("paper_house")
    faults = [parse_fault(f"{r}:halt-at-step:1", list(sc.robots)) for r in sc.robots]
    r = run_simulated("Could you please find an apple and a banana?", sc, paper_tables(),
                      make_planner("grounded"), faults=faults)
    kept = {st.object: r.allocation[st.id] for st in r.subtasks}
    assert sorted(kept) == ["apple", "banana"]
    for a in kept.values():
        assert a.robot in r.halted
        assert a.reason == f"{a.robot} halted before finishing it; no robot able to take it over is left"
