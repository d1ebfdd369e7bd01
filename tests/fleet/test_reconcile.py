"""Lost calls reconciled on a real fleet: a robot killed mid-pick or mid-place leaves each
object's fate known and matching the world; a robot that stops reporting mid-skill is caught
by its missed heartbeats, before its call's deadline."""

from __future__ import annotations

import asyncio
import signal
import time

from fleetcheck import state
from fleetproc import LocalFleet
from test_faults import run_and_strike

from onsite.pipeline import RunResult

SLOW = ("--time-scale", "0.05")
"""A pick takes 0.4 s, a place 0.25 s: long enough to strike in the middle."""


def started(skill: str):  # type: ignore[no-untyped-def]
    return lambda e: e.phase == "started" and e.call.skill == skill


def demo_fleet_of(fleet: LocalFleet) -> None:
    fleet.world()
    fleet.robot("robot1", *SLOW)
    fleet.robot("robot2", *SLOW)
    fleet.wait(["robot1", "robot2"])


def fate_note(result: RunResult, obj: str) -> str:
    return next(n for n in result.notes if n.startswith(f"{obj}: "))


def test_sigkill_during_pick_leaves_the_object_in_its_room(new_fleet: LocalFleet) -> None:
    demo_fleet_of(new_fleet)
    result = asyncio.run(run_and_strike(new_fleet, "robot1", started("pick"), signal.SIGKILL))
    world = state(new_fleet)
    assert world.location["apple"] == "kitchen" and "robot1" in result.halted
    assert fate_note(result, "apple").startswith("apple: still in its room: in kitchen")
    assert fate_note(result, "apple").endswith("learnt from the world")
    assert result.delivered == ["banana"] and "apple" in result.undelivered


def test_sigkill_during_place_leaves_the_object_lost_in_transit(new_fleet: LocalFleet) -> None:
    demo_fleet_of(new_fleet)
    result = asyncio.run(run_and_strike(new_fleet, "robot1", started("place"), signal.SIGKILL))
    world = state(new_fleet)
    assert world.location["apple"] == "carried by robot1" and "apple" not in world.delivered
    assert fate_note(result, "apple").startswith("apple: lost in transit (held by robot1): robot1 halted")
    assert fate_note(result, "apple").endswith("learnt from the world")
    assert "apple" in result.undelivered and result.delivered == ["banana"]


def test_a_robot_that_stops_reporting_mid_skill_is_caught_by_its_heartbeats(
        new_fleet: LocalFleet) -> None:
    new_fleet.world()
    new_fleet.robot("robot1", "--time-scale", "1")  # a pick takes 8 s: its deadline is 18 s
    new_fleet.wait(["robot1"])
    began = time.monotonic()
    result = asyncio.run(run_and_strike(new_fleet, "robot1", lambda e: e.phase == "started",
                                        signal.SIGSTOP, wait=1))
    took = time.monotonic() - began
    robot1 = result.robots["robot1"]
    assert robot1.halted and len(robot1.steps) == 1
    assert "heartbeats missed" in (robot1.halt_reason or "")  # before the lease and the deadline
    assert took < 8, f"caught after {took:.1f} s"
