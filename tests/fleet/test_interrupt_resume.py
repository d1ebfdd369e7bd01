"""Runs that end cleanly and resume, with real processes: SIGINT on the coordinator cancels
every call in flight and prints the partial result; a coordinator killed mid-run is resumed
from its journal without running a completed skill again."""

from __future__ import annotations

import asyncio
import json
import signal
from pathlib import Path

import pytest
from fleetcheck import DEMO, coordinator, in_process, state, steps, strike_at
from fleetproc import LocalFleet

from onsite.errors import UsageError
from onsite.fleet.run.coordinator import Fleet, run_fleet
from onsite.fleet.wire.session import Endpoints
from onsite.planning.planners.registry import make_planner


def slow_fleet(fleet: LocalFleet, scale: float = 0.05) -> None:
    fleet.world()
    for robot in ("robot1", "robot2"):
        fleet.robot(robot, "--time-scale", str(scale))
    fleet.wait(["robot1", "robot2"])


def test_sigint_cancels_the_calls_in_flight_and_prints_the_partial_result(
        new_fleet: LocalFleet, tmp_path: Path) -> None:
    slow_fleet(new_fleet)
    proc = coordinator(new_fleet, DEMO, "--journal", str(tmp_path / "run.jsonl"))
    asyncio.run(strike_at(new_fleet, proc, "pick", signal.SIGINT))
    out, err = proc.communicate(timeout=60)
    assert proc.returncode == 130, err
    result = json.loads(out)
    assert any(n.startswith("interrupted by SIGINT") for n in result["notes"])
    assert not result["success"] and result["halted"]
    world = state(new_fleet)
    assert not [o for o, where in world.location.items() if where.startswith("carried by")]
    assert all(not body.held for body in world.bodies.values())


def test_a_run_resumed_after_a_coordinator_sigkill_redoes_no_completed_skill(
        new_fleet: LocalFleet, tmp_path: Path) -> None:
    slow_fleet(new_fleet)
    journal = tmp_path / "run.jsonl"
    proc = coordinator(new_fleet, DEMO, "--journal", str(journal))
    asyncio.run(strike_at(new_fleet, proc, "pick", signal.SIGKILL))
    proc.wait(timeout=30)
    resumed = coordinator(new_fleet, "--resume", str(journal))
    out, err = resumed.communicate(timeout=120)
    assert resumed.returncode == 0, err
    result = json.loads(out)
    assert result["success"] and result["delivered"] == ["apple", "banana"]
    world = state(new_fleet)
    local = steps(in_process())
    assert sum(world.applied.values()) == sum(world.calls.values()) == local  # none ran twice
    starts = [r for r in map(json.loads, journal.read_text().splitlines()) if r.get("kind") == "run"]
    assert [r["resumed"] for r in starts] == [False, True]  # the journal says which run resumed


def _fleet(fleet: LocalFleet, busy_timeout: float | None = None) -> Fleet:
    return Fleet(endpoints=Endpoints(connect=(fleet.endpoint,)), name=fleet.name,
                 wait=["robot1", "robot2"], wait_timeout=10.0, busy_timeout=busy_timeout)


def test_a_run_after_a_coordinator_sigkill_waits_for_the_call_it_left(new_fleet: LocalFleet) -> None:
    """The dead run's robot finishes its call; the next run waits for it instead of spending its
    search on ``busy:`` failures."""
    slow_fleet(new_fleet, 0.05)
    proc = coordinator(new_fleet, DEMO)
    asyncio.run(strike_at(new_fleet, proc, "navigation", signal.SIGKILL))
    proc.wait(timeout=30)
    result = run_fleet(DEMO, make_planner("grounded"), _fleet(new_fleet))
    reasons = [s.reason or "" for t in result.robots.values() for s in t.steps]
    assert reasons and not [r for r in reasons if "busy" in r]
    assert all(t.steps for t in result.robots.values())  # neither robot was left out


def test_a_run_beside_another_leaves_out_a_robot_still_busy(new_fleet: LocalFleet) -> None:
    """Both robots run another coordinator's calls past the wait: the run names them, not a
    search of every room."""
    slow_fleet(new_fleet, 0.1)
    proc = coordinator(new_fleet, DEMO)
    try:
        asyncio.run(strike_at(new_fleet, proc, "navigation", None))
        with pytest.raises(UsageError, match="still running another run's call") as err:
            run_fleet(DEMO, make_planner("grounded"), _fleet(new_fleet, busy_timeout=0.2))
    finally:
        proc.kill()
        proc.wait(timeout=30)
    assert "robot1: left out of this run, still running call" in str(err.value)
