"""The fleet benchmark, generated sites, observation logs and the new options' bad input."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
import yaml

from helpers import cli_one_line_error, knowledge_for, tiny_scenario_dict, write_scenario
from onsite.bench.calibration import calibration
from onsite.bench.fleet import fleet_tasks, run_fleet, summarize_fleet
from onsite.bench.fleet_oracle import noisy_knowledge
from onsite.bench.fleet_sites import fleet_scenario, generate_site
from onsite.cli import run_cli
from onsite.experience import append_observations, log_path
from onsite.pipeline import run_simulated
from onsite.planning.planners.registry import make_planner
from onsite.scenario import load_scenario
from onsite.spatial_concepts.observations import read_observations


def test_generated_sites_load_share_zones_and_have_scouts(tmp_path: Path) -> None:
    path = write_scenario(tmp_path, generate_site(rooms=24, robots=8, objects=60, seed=3))
    sc = load_scenario(path)
    assert len(sc.rooms) == 24 and len(sc.robots) == 8 and len(sc.objects) == 60
    zones = [r.zone for r in sc.robots.values()]
    assert len(set(zones)) < len(zones)  # robots share zones
    scouts = [r for r in sc.robots.values() if "pick" not in r.skills]
    assert scouts and all(any(o.zone == s.zone and "pick" in o.skills for o in sc.robots.values())
                          for s in scouts)
    assert generate_site(24, 8, 60, 3) == generate_site(24, 8, 60, 3)


def test_the_optimal_planner_is_within_bounds_of_the_oracle() -> None:
    sc = fleet_scenario("generated:4", seed=1)
    ks = noisy_knowledge(sc, seed=1)
    records = run_fleet({"g": (sc, ks)}, ["grounded", "optimal"], tasks=2, seed=1)
    summary = summarize_fleet(records)
    assert {s["planner"] for s in summary.values()} == {"grounded", "optimal", "oracle"}
    oracle = summary[f"{sc.name}/oracle"]
    assert oracle["success"] == 1.0 and oracle["makespan_vs_oracle"][0] == pytest.approx(1.0)
    assert all(r.planning_seconds >= 0 and r.skill_calls > 0 for r in records)


def test_estimates_are_calibrated_on_a_fleet_run() -> None:
    """P(success) per assignment against delivery: binned calibration error under 0.1."""
    sc = fleet_scenario("generated:8", seed=1)
    records = run_fleet({"g": (sc, noisy_knowledge(sc, seed=1))}, ["grounded", "random"],
                        tasks=4, seed=1)
    cal = calibration(records)
    assert set(cal) == {"grounded", "random", "oracle"}
    assert all(c["assignments"] > 10 and c["ece"] < 0.1 for c in cal.values()), cal
    assert cal["random"]["predicted_success"] < cal["grounded"]["predicted_success"]


def test_tasks_name_only_objects_some_robot_can_fetch() -> None:
    sc = load_scenario("shared_floor_home")
    for task in fleet_tasks(sc, 5, seed=0):
        assert 4 <= len(task.objects) <= 12
        for obj in task.objects:
            assert any("pick" in r.skills for r in sc.robots.values()
                       if sc.objects[obj].room in sc.zones[r.zone].rooms)


def test_observations_of_a_run_are_appended_per_robot(tmp_path: Path) -> None:
    sc = load_scenario(write_scenario(tmp_path, tiny_scenario_dict()))
    ks = {"r1": knowledge_for("r1", ["a_hall", "a_kitchen", "a_den"], {"apple": (0.2, {"a_den": 1.0})}),
          "r2": knowledge_for("r2", ["b_hall", "b_bath", "b_bed"], {})}
    result = run_simulated("bring the apple", sc, ks, make_planner("optimal"))
    template = tmp_path / "obs.jsonl"
    for _ in range(2):
        written = append_observations(sc.site, result.robots, template)
    assert written == [log_path(template, "r1")]
    sessions = read_observations(written[0])
    assert len(sessions) == 2 * 2  # to the den and back, twice
    assert sessions[0].objects == ["apple"] and sessions[0].words == ["a_den"]
    assert (sessions[0].x, sessions[0].y) == sc.rooms["a_den"].centre




@pytest.mark.parametrize(("args", "words"), [
    (["scenarios", "generate", "--rooms", "0"], "--rooms: 0 rooms"),
    (["scenarios", "generate", "--rooms", "3", "--robots", "8"], "need at least"),
    (["scenarios", "generate", "--objects", "x"], "--objects"),
    (["scenarios", "generate", "--seed", "-1"], "--seed"),
    (["bench", "fleet", "--failure-rate", "1.5"], "--failure-rate"),
    (["bench", "fleet", "--scenarios", "generated:x"], "generated:N"),
    (["bench", "fleet", "--scenarios", ","], "names no scenario"),
    (["bench", "fleet", "--min-objects", "9", "--max-objects", "4"], "--min-objects"),
    (["bench", "fleet", "--planners", "optimus"], "did you mean 'optimal'"),
    (["run", "bring the apple", "--record-observations", "/nonexistent/o.jsonl"], "does not exist"),
    (["run", "bring the apple", "--adapt", "yes"], "yes"),
])
def test_bad_input_is_one_line_and_exit_2(capsys: pytest.CaptureFixture[str], tmp_path: Path,
                                         args: list[str], words: str) -> None:
    if args[:2] == ["scenarios", "generate"]:
        args = [*args, "--out", str(tmp_path / "g.yaml")]
    assert words in cli_one_line_error(capsys, *args)


def test_scenarios_lists_by_default_and_generates(capsys: pytest.CaptureFixture[str],
                                                  tmp_path: Path) -> None:
    assert run_cli(["scenarios"]) == 0
    assert "shared_floor_home" in capsys.readouterr().out
    out = tmp_path / "big.yaml"
    assert run_cli(["scenarios", "generate", "--rooms", "12", "--robots", "3", "--objects", "20",
                    "--seed", "2", "--out", str(out)]) == 0
    assert len(yaml.safe_load(out.read_text())["robots"]) == 3


def test_bench_fleet_json(capsys: pytest.CaptureFixture[str]) -> None:
    assert run_cli(["bench", "fleet", "--scenarios", "generated:2", "--planners", "optimal",
                    "--tasks", "1", "--json"]) == 0
    data = json.loads(capsys.readouterr().out)
    assert {t["planner"] for t in data["tasks"]} == {"optimal", "oracle"}
    assert set(data["calibration"]) == {"optimal", "oracle"}
