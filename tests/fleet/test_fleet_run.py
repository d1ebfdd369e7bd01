"""The demo through a real fleet (world + two robot processes + coordinator) on loopback."""

from __future__ import annotations

import asyncio
import json
import logging
import subprocess
import sys

import pytest
from fleetproc import LocalFleet

from onsite.fleet.run.coordinator import Fleet, run_fleet
from onsite.fleet.security.owner import OWNER_ENV
from onsite.fleet.wire.session import Endpoints
from onsite.knowledge_sets import resolve_knowledge
from onsite.pipeline import RunResult, run_simulated
from onsite.planning.planners.registry import make_planner
from onsite.scenario import load_scenario

DEMO = "Could you please find an apple and a banana?"


def options(fleet: LocalFleet, **kw: object) -> Fleet:
    return Fleet(endpoints=Endpoints(connect=(fleet.endpoint,)), name=fleet.name, **kw)  # type: ignore[arg-type]


def in_process() -> RunResult:
    sc = load_scenario("paper_house")
    return run_simulated(DEMO, sc, resolve_knowledge("paper_tables", sc), make_planner("grounded"))


def calls(result: RunResult) -> dict[str, list[tuple[str, str, str]]]:
    return {r: [(s.skill.value, s.argument, s.outcome.value) for s in t.steps]
            for r, t in result.robots.items() if t.steps}


def test_demo_through_the_fleet_delivers_what_the_in_process_run_delivers(fresh_world: LocalFleet) -> None:
    fleet_run = run_fleet(DEMO, make_planner("grounded"), options(fresh_world, wait=2))
    local = in_process()
    assert fleet_run.clock == "wall" and local.clock == "simulated"
    assert fleet_run.delivered == local.delivered == ["apple", "banana"]
    assert calls(fleet_run) == calls(local)  # same skill calls and outcomes, robot by robot
    r1, r2 = fleet_run.robots["robot1"].steps, fleet_run.robots["robot2"].steps
    assert r1[0].start < r2[-1].end and r2[0].start < r1[-1].end  # the robots overlapped in time


def test_fleet_status_lists_live_robots_with_skills_and_places(fresh_world: LocalFleet) -> None:
    out = subprocess.run([sys.executable, "-m", "onsite", "fleet", "status", "--fleet-name", fresh_world.name,
                          "--connect", fresh_world.endpoint, "--json"], capture_output=True, text=True,
                         env=fresh_world.env, timeout=60, check=True)
    rows = {r["robot"]: r for r in json.loads(out.stdout)}
    assert sorted(rows) == ["robot1", "robot2"]
    assert "kitchen" in rows["robot1"]["places"] and "pick" in rows["robot2"]["skills"]
    assert rows["robot1"]["pid"] == fresh_world.pid("robot1")


def test_cli_run_on_the_fleet_prints_wall_clock_json(fresh_world: LocalFleet) -> None:
    out = subprocess.run([sys.executable, "-m", "onsite", "run", DEMO, "--planner", "grounded", "--fleet",
                          "--connect", fresh_world.endpoint, "--fleet-name", fresh_world.name,
                          "--wait-robots", "robot1,robot2", "--json"],
                         capture_output=True, text=True, env=fresh_world.env, timeout=120)
    assert out.returncode == 0, out.stderr
    result = json.loads(out.stdout)
    assert result["clock"] == "wall" and result["success"]
    assert sorted(r for r, t in result["robots"].items() if t["steps"]) == ["robot1", "robot2"]


def test_waiting_for_a_robot_that_never_comes_names_it(fresh_world: LocalFleet,
                                                       caplog: pytest.LogCaptureFixture) -> None:
    from onsite.errors import UsageError
    from onsite.fleet.run.coordinator import arun_fleet

    # the message names whoever answered in any look of the wait: on 2 cores shared with the
    # embedded model's tests, the last look (1 s to answer) once came back empty
    caplog.set_level(logging.DEBUG, logger="onsite.fleet.wire.discovery")  # each look, on failure
    opts = options(fresh_world, wait=["robot1", "robot9"], wait_timeout=10.0)
    try:
        asyncio.run(arun_fleet(DEMO, make_planner("grounded"), opts))
    except UsageError as err:
        assert "robot9" in str(err) and "live during the wait: robot1, robot2" in str(err)
    else:
        raise AssertionError("waiting for a missing robot did not fail")


def test_a_world_left_over_from_an_earlier_run_is_said(fresh_world: LocalFleet,
                                                      monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv(OWNER_ENV, fresh_world.env[OWNER_ENV])  # a fresh world is the owner's
    first = run_fleet(DEMO, make_planner("grounded"), options(fresh_world, wait=2))
    again = run_fleet(DEMO, make_planner("grounded"), options(fresh_world, wait=2))
    fresh = run_fleet(DEMO, make_planner("grounded"), options(fresh_world, wait=2, fresh=True))
    said = "the simulated world is as earlier runs left it"
    assert not [n for n in first.notes if said in n] and not [n for n in fresh.notes if said in n]
    [note] = [n for n in again.notes if said in n]
    assert note.endswith("delivered: apple, banana); a fresh world starts over")
