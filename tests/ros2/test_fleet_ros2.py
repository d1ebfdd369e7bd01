"""The demo on simulated ROS 2 robots over real DDS: two ``onsite ros2 sim-robot``, two ``onsite
robot serve --backend ros2`` and ``onsite run --fleet`` at time scale 0.1 (skills take a
fraction of a second, drives seconds); a sim-robot SIGKILLed mid-navigation halts its robot."""

from __future__ import annotations

import asyncio
import json
import os
import signal
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from subprocess import Popen
from typing import Any

import pytest
from fleetproc import LocalFleet, make_fleet, own_knowledge
from ros2proc import Ros2Domain

from onsite.fleet.run.coordinator import Fleet, arun_fleet
from onsite.fleet.wire.discovery import wait_for_robots
from onsite.fleet.wire.protocol import StepEvent, robot_key
from onsite.fleet.wire.session import Bridge, Endpoints, close_session, open_session_waiting, text
from onsite.pipeline import RunResult
from onsite.planning.planners.registry import make_planner

pytestmark = pytest.mark.xdist_group("ros2_fleet")  # one worker: the tests share the fleet, in order
DEMO = "Could you please find an apple and a banana?"
TIME_SCALE = 0.1
ROBOTS = ("robot1", "robot2")


@pytest.fixture(scope="module")
def ros2_fleet(ros2: Ros2Domain, sure_house: Path, tmp_path_factory: pytest.TempPathFactory,
               ) -> Iterator[tuple[dict[str, Popen[bytes]], LocalFleet]]:
    """A simulated ROS 2 robot per robot and its ``robot serve --backend ros2``, shared by the
    module's tests (each retrieves other objects)."""
    tmp_path = tmp_path_factory.mktemp("ros2_fleet")
    fleet = make_fleet(tmp_path, "ros2" + tmp_path.name[-8:].replace("_", ""))
    fleet.env.update({k: v for k, v in ros2.env.items() if k.startswith("ROS_")})
    configs = ros2.sim_robots(dict.fromkeys(ROBOTS, TIME_SCALE), "--scenario", str(sure_house))
    sims = dict(zip(ROBOTS, ros2.procs[-2:], strict=True))
    try:
        for robot in ROBOTS:
            hub = ("--listen" if robot == ROBOTS[0] else "--connect", fleet.endpoint)
            fleet.start(robot, "robot", "serve", "--robot", robot, "--scenario", "paper_house",
                        "--fleet-name", fleet.name, *hub,
                        "--knowledge", str(own_knowledge(fleet, robot)), "--backend", "ros2",
                        "--ros-config", str(configs[robot]))
        asyncio.run(_robots_live(fleet))
        yield sims, fleet
    finally:
        fleet.stop()


async def _robots_live(fleet: LocalFleet, robots: tuple[str, ...] = ROBOTS) -> None:
    """Wait until ``robots`` are live on the fleet (the first is its hub)."""
    session = await open_session_waiting(Endpoints(connect=(fleet.endpoint,)), timeout=60)
    try:
        await wait_for_robots(Bridge(session, asyncio.get_running_loop()), fleet.name,
                              list(robots), timeout=60)
    finally:
        close_session(session)


def test_the_demo_delivers_both_objects_on_simulated_ros2_robots_with_overlapping_steps(
        ros2_fleet: tuple[dict[str, Popen[bytes]], LocalFleet]) -> None:
    _, fleet = ros2_fleet
    out = subprocess.run([sys.executable, "-m", "onsite", "run", DEMO, "--planner", "grounded",
                          "--fleet", "--connect", fleet.endpoint, "--fleet-name", fleet.name,
                          "--wait-robots", ",".join(ROBOTS), "--json"],
                         capture_output=True, text=True, env=fleet.env, timeout=120)
    assert out.returncode == 0, out.stderr
    result = json.loads(out.stdout)
    assert result["clock"] == "wall" and result["success"]
    assert sorted(result["delivered"]) == ["apple", "banana"]
    r1, r2 = (result["robots"][r]["steps"] for r in ROBOTS)
    assert r1[0]["start"] < r2[-1]["end"] and r2[0]["start"] < r1[-1]["end"]  # overlapped


async def _run_killing_sim_mid_drive(fleet: LocalFleet, sim: Popen[bytes]) -> RunResult:
    """An orange fetched; robot1's simulated ROS 2 robot SIGKILLed once robot1, holding it,
    drives to deliver it."""
    session = await open_session_waiting(Endpoints(connect=(fleet.endpoint,)))
    bridge = Bridge(session, asyncio.get_running_loop())
    picked: list[StepEvent] = []
    struck: list[StepEvent] = []

    def on_event(sample: Any) -> None:
        event = StepEvent.model_validate_json(text(sample.payload))
        if event.phase == "finished" and event.call.skill == "pick" and event.outcome and event.outcome.ok:
            picked.append(event)
        if picked and not struck and event.phase == "started" and event.call.skill == "navigation":
            os.kill(sim.pid, signal.SIGKILL)
            struck.append(event)

    bridge.subscribe(robot_key(fleet.name, "robot1", "events"), on_event)
    options = Fleet(endpoints=Endpoints(connect=(fleet.endpoint,)), name=fleet.name, wait=list(ROBOTS))
    try:
        result = await asyncio.wait_for(arun_fleet("Please find an orange", make_planner("grounded"),
                                                   options), 60)
    finally:
        bridge.close()
        close_session(session)
    assert struck, "robot1 never drove with the orange"
    return result


def test_a_sim_robot_killed_mid_navigation_halts_its_robot_with_its_object_reported(
        ros2_fleet: tuple[dict[str, Popen[bytes]], LocalFleet]) -> None:
    sims, fleet = ros2_fleet
    result = asyncio.run(_run_killing_sim_mid_drive(fleet, sims["robot1"]))
    robot1 = result.robots["robot1"]
    assert robot1.halted and "does not answer" in (robot1.halt_reason or ""), result.notes
    assert result.delivered == [] and result.undelivered == ["orange"]
    orange = next(r for r in result.results if r.object == "orange")
    assert orange.status != "delivered" and orange.reason
    assert any(note.startswith("orange:") and "held by robot1" in note for note in result.notes), result.notes


