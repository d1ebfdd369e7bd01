"""A real robot's shape on a secure fleet: a ROS 1 robot (``ros sim-robot``) behind ``robot serve
--backend ros1``, on mutual TLS and the router's access control, runs one 30 s navigation; its
heartbeats reach the coordinator all along, so it is never taken for stalled."""

from __future__ import annotations

import asyncio
import subprocess
import sys
import time
from pathlib import Path

import pytest
from fleetproc import free_port
from rosproc import RosMaster, end, wait_for_file

from onsite.core.skills import Outcome, Skill, SkillCall
from onsite.fleet.run.remote import Liveliness, RemoteRobotBackend
from onsite.fleet.security.secure import config_path, make_keys, robot_config
from onsite.fleet.wire.discovery import wait_for_robots
from onsite.fleet.wire.session import Bridge, Endpoints, close_session, open_session_waiting
from onsite.knowledge import save_knowledge
from onsite.knowledge_sets import paper_tables

pytestmark = pytest.mark.filterwarnings("ignore:notifyAll:DeprecationWarning")  # rospy's own
FLEET = "sros"
WALL = 30.0
"""Wall seconds the navigation should last."""
TRAVEL = 22.9
"""Simulated seconds robot2 drives from front_of_stairs to parent_room."""


async def _navigate(keys: Path) -> tuple[Outcome, float]:
    """One navigation of robot2 as a run's coordinator sends it (silent for 3 heartbeats: a
    stall), its outcome and wall seconds."""
    session = await open_session_waiting(Endpoints(config_file=config_path(keys, "coordinator")),
                                         timeout=60)
    bridge = Bridge(session, asyncio.get_running_loop())
    try:
        liveliness = Liveliness(bridge, FLEET)
        await wait_for_robots(bridge, FLEET, ["robot2"], timeout=60)
        while "robot2" not in liveliness.live:  # its token, as the coordinator's tracker saw it
            await asyncio.sleep(0.05)
        backend = RemoteRobotBackend(bridge, FLEET, "robot2", liveliness)
        began = time.monotonic()
        outcome = await backend.execute(SkillCall(skill=Skill.NAVIGATION, argument="parent_room"))
        return outcome, time.monotonic() - began
    finally:
        bridge.close()
        close_session(session)


def test_a_30_s_skill_of_a_ros_robot_on_a_secure_fleet(sure_house: Path, tmp_path: Path) -> None:
    ros = RosMaster(tmp_path).up(core="rosmaster")
    endpoint = f"tls/127.0.0.1:{free_port()}"
    keys = tmp_path / "keys"
    make_keys(keys, FLEET, ["robot2"], endpoint)
    knowledge = save_knowledge({"robot2": paper_tables()["robot2"]}, tmp_path / "knowledge")[0]
    config = tmp_path / "robot2.yaml"
    onsite = (sys.executable, "-m", "onsite")
    procs: list[subprocess.Popen[bytes]] = []
    try:
        procs.append(ros.sim_robot("robot2", WALL / TRAVEL * 1.05, config, "--scenario",
                                   str(sure_house)))
        procs.append(ros.start("router", *onsite, "fleet", "router", "--listen", endpoint,
                               "--zenoh-config", str(config_path(keys, "router"))))
        wait_for_file(config, procs[0])
        procs.append(ros.start("robot2", *onsite, "robot", "serve", "--robot", "robot2",
                               "--fleet-name", FLEET, "--zenoh-config",
                               str(robot_config(keys, "robot2")), "--backend", "ros1",
                               "--ros-config", str(config), "--knowledge", str(knowledge),
                               "--scenario", str(sure_house)))
        outcome, wall = asyncio.run(_navigate(keys))
    finally:
        end(procs)
        ros.stop()
    assert outcome.ok, outcome.reason
    assert wall >= WALL  # 60 heartbeats, every one of which had to arrive
