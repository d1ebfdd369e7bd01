"""The demo on simulated ROS robots: roscore, two ``onsite ros sim-robot``, two ``onsite robot
serve --backend ros1`` and ``onsite run --fleet``; a sim-robot SIGKILLed mid-run halts its robot."""

from __future__ import annotations

import asyncio
import json
import os
import signal
import subprocess
import sys
from collections.abc import Iterator
from subprocess import Popen
from typing import Any

import pytest
from fleetproc import LocalFleet, make_fleet, own_knowledge
from rosproc import RosMaster, end, ros_env, wait_for_file

from onsite.fleet.run.coordinator import Fleet, arun_fleet
from onsite.fleet.wire.discovery import wait_for_robots
from onsite.fleet.wire.protocol import StepEvent, robot_key
from onsite.fleet.wire.session import Bridge, Endpoints, close_session, open_session_waiting, text
from onsite.pipeline import RunResult
from onsite.planning.planners.registry import make_planner

pytestmark = pytest.mark.filterwarnings("ignore:notifyAll:DeprecationWarning")  # rospy's own
DEMO = "Could you please find an apple and a banana?"
TIME_SCALE = 0.02
ROBOTS = ("robot1", "robot2")


@pytest.fixture(scope="module")
def ros_fleet(master: RosMaster, tmp_path_factory: pytest.TempPathFactory,
              ) -> Iterator[tuple[list[Popen[bytes]], LocalFleet]]:
    """On the session's roscore: a simulated ROS robot per robot, and its ``robot serve
    --backend ros1``, shared by the module's tests (each retrieves other objects)."""
    tmp_path = tmp_path_factory.mktemp("ros_fleet")
    fleet = make_fleet(tmp_path, "ros" + tmp_path.name[-8:].replace("_", ""))
    fleet.env.update(ros_env(master.port))
    configs = {r: tmp_path / f"{r}.yaml" for r in ROBOTS}
    sims = [master.sim_robot(r, TIME_SCALE, configs[r]) for r in ROBOTS]
    try:
        for robot, sim in zip(ROBOTS, sims, strict=True):
            wait_for_file(configs[robot], sim)
        for robot in ROBOTS:
            hub = ("--listen" if robot == ROBOTS[0] else "--connect", fleet.endpoint)
            fleet.start(robot, "robot", "serve", "--robot", robot, "--fleet-name", fleet.name, *hub,
                        "--knowledge", str(own_knowledge(fleet, robot)), "--backend", "ros1",
                        "--ros-config", str(configs[robot]),
                        "--scenario", "paper_house")  # the paper's tables have no positions
        asyncio.run(_robots_live(fleet))
        yield sims, fleet
    finally:
        fleet.stop()
        end(sims)


async def _robots_live(fleet: LocalFleet, robots: tuple[str, ...] = ROBOTS) -> None:
    """Wait until ``robots`` are live on the fleet (the first is its hub)."""
    session = await open_session_waiting(Endpoints(connect=(fleet.endpoint,)), timeout=60)
    try:
        await wait_for_robots(Bridge(session, asyncio.get_running_loop()), fleet.name,
                              list(robots), timeout=60)
    finally:
        close_session(session)


def test_the_demo_runs_on_simulated_ros_robots_with_overlapping_steps(
        ros_fleet: tuple[list[Popen[bytes]], LocalFleet]) -> None:
    _, fleet = ros_fleet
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


async def _run_killing_sim_after_pick(fleet: LocalFleet, sim: Popen[bytes]) -> RunResult:
    """An orange fetched; robot1's simulated ROS robot SIGKILLed once robot1 has picked it."""
    session = await open_session_waiting(Endpoints(connect=(fleet.endpoint,)))
    bridge = Bridge(session, asyncio.get_running_loop())
    struck: list[StepEvent] = []

    def on_event(sample: Any) -> None:
        event = StepEvent.model_validate_json(text(sample.payload))
        picked = event.phase == "finished" and event.call.skill == "pick"
        if not struck and picked and event.outcome is not None and event.outcome.ok:
            os.kill(sim.pid, signal.SIGKILL)
            struck.append(event)

    bridge.subscribe(robot_key(fleet.name, "robot1", "events"), on_event)
    options = Fleet(endpoints=Endpoints(connect=(fleet.endpoint,)), name=fleet.name,
                           wait=list(ROBOTS))
    try:
        result = await asyncio.wait_for(arun_fleet("Please find an orange", make_planner("grounded"),
                                                   options), 60)
    finally:
        bridge.close()
        close_session(session)
    assert struck, "robot1 never picked its object"
    return result


def test_a_sim_robot_killed_mid_run_halts_its_robot_with_its_object_reported(
        ros_fleet: tuple[list[Popen[bytes]], LocalFleet]) -> None:
    sims, fleet = ros_fleet
    result = asyncio.run(_run_killing_sim_after_pick(fleet, sims[0]))
    robot1 = result.robots["robot1"]
    assert robot1.halted and "does not answer" in (robot1.halt_reason or "")
    assert result.delivered == [] and result.undelivered == ["orange"]
    orange = next(r for r in result.results if r.object == "orange")
    assert orange.status != "delivered" and orange.reason
