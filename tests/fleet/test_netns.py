"""Across "machines": robots, world and coordinator each in its own network namespace, through
a router in the root namespace; a cut link and a router restart are survived."""

from __future__ import annotations

import asyncio
import json
import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import pytest
from fleetproc import TIME_SCALE
from netns import Network, unavailable
from routed import RoutedFleet, fleet_name, routed_fleet, user_config, wait_live, wait_session

from onsite.fleet.wire.protocol import StepEvent, robot_key
from onsite.fleet.wire.session import Bridge, Endpoints, close_session, open_session, text

REASON = unavailable()
pytestmark = pytest.mark.skipif(REASON is not None, reason=f"network namespaces: {REASON}")
DEMO = "Could you please find an apple and a banana?"
ROLES = ("world", "robot1", "robot2", "coordinator")


@dataclass
class Spread:
    """A fleet spread over namespaces: ``fleet.endpoint`` is the router on loopback, for the test."""

    fleet: RoutedFleet
    net: Network
    port: int

    def router_on(self, role: str) -> str:
        """The router's endpoint as ``role``'s namespace reaches it."""
        return f"tcp/{self.net.links[role].host}:{self.port}"

    def router(self) -> subprocess.Popen[bytes]:
        listens = [self.fleet.endpoint, *(self.router_on(r) for r in ROLES)]
        args = [a for e in listens for a in ("--listen", e)]
        proc: subprocess.Popen[bytes] = self.fleet.start("router", "fleet", "router", *args)
        return proc

    def start(self, role: str, *args: str) -> subprocess.Popen[bytes]:
        """``python -m onsite ARGS`` inside ``role``'s namespace."""
        log = self.fleet.logs / f"{role}-{len(self.fleet.procs)}.log"
        with log.open("wb") as out:
            proc = subprocess.Popen(["ip", "netns", "exec", self.net.links[role].ns, sys.executable,
                                     "-m", "onsite", *args], stdout=out, stderr=subprocess.STDOUT,
                                    env=self.fleet.env)
        self.fleet.procs.append((role, proc, log))
        return proc

    def robot(self, robot: str, *extra: str) -> subprocess.Popen[bytes]:
        return self.start(robot, "robot", "serve", "--robot", robot, "--fleet-name", self.fleet.name,
                          "--time-scale", str(TIME_SCALE), "--knowledge", "paper_tables", *extra)

    def run(self) -> dict[str, object]:
        """The demo from the coordinator's namespace, its ``--json`` result."""
        args = ["run", DEMO, "--planner", "grounded", "--model", "scripted", "--fleet", "--fleet-name",
                self.fleet.name, "--connect", self.router_on("coordinator"), "--wait-robots",
                "robot1,robot2", "--json"]
        out = subprocess.run(["ip", "netns", "exec", self.net.links["coordinator"].ns, sys.executable,
                              "-m", "onsite", *args],
                             capture_output=True, text=True, env=self.fleet.env, timeout=180)
        result: dict[str, object] = json.loads(out.stdout)
        assert out.returncode == (0 if result["success"] else 1), out.stderr
        return result


@pytest.fixture
def spread(tmp_path: Path) -> Iterator[Spread]:
    """World, robot1 (on a user's Zenoh config), robot2 and the coordinator, each in a namespace."""
    net = Network()
    fleet = routed_fleet(tmp_path, fleet_name(tmp_path))
    try:
        for role in ROLES:
            net.add(role)
        s = Spread(fleet=fleet, net=net, port=int(fleet.endpoint.rsplit(":", 1)[1]))
        s.router()
        wait_session(fleet.endpoint)
        s.start("world", "fleet", "world", "--fleet-name", fleet.name, "--connect", s.router_on("world"))
        # a user's file whose own lease (20 s) onsite replaces
        config = user_config(tmp_path / "robot1.json", s.router_on("robot1"), lease_ms=20000)
        s.robot("robot1", "--zenoh-config", str(config))
        s.robot("robot2", "--connect", s.router_on("robot2"))
        fleet.wait(["robot1", "robot2"])
        yield s
    finally:
        fleet.stop()
        net.remove()


def delivered(result: dict[str, object]) -> list[str]:
    return sorted(o["object"] for o in result["results"]  # type: ignore[attr-defined]
                  if o["status"] == "delivered")


def test_the_demo_runs_with_every_role_in_its_own_namespace(spread: Spread) -> None:
    result = spread.run()
    assert result["success"] and delivered(result) == ["apple", "banana"]


def test_a_cut_link_is_caught_by_the_lease_and_the_robot_reconnects(spread: Spread) -> None:
    endpoint, name = spread.fleet.endpoint, spread.fleet.name
    spread.net.cut("robot1")
    lost = asyncio.run(wait_live(endpoint, name, lambda live: live == ["robot2"], timeout=10.0))
    spread.net.cut("robot1", down=False)
    back = asyncio.run(wait_live(endpoint, name, lambda live: live == ["robot1", "robot2"], timeout=30.0))
    print(f"cut link: robot1 lost after {lost:.2f} s (lease 2 s; its file said 20 s), "
          f"back {back:.2f} s after the link came up")
    assert lost < 5.0
    result = spread.run()
    assert result["success"] and delivered(result) == ["apple", "banana"]


def test_a_link_cut_during_a_run_halts_that_robot_and_the_others_finish(spread: Spread) -> None:
    session = open_session(Endpoints(connect=(spread.fleet.endpoint,)))
    cut: list[float] = []

    def on_event(sample: object) -> None:
        event = StepEvent.model_validate_json(text(sample.payload))  # type: ignore[attr-defined]
        if not cut and event.phase == "finished" and event.call.skill == "pick":
            spread.net.cut("robot1")
            cut.append(time.monotonic())

    async def run() -> dict[str, object]:
        bridge = Bridge(session, asyncio.get_running_loop())
        bridge.subscribe(robot_key(spread.fleet.name, "robot1", "events"), on_event)
        try:
            return await asyncio.to_thread(spread.run)
        finally:
            bridge.close()

    try:
        result = asyncio.run(run())
    finally:
        close_session(session)
    assert cut, "robot1 never picked"
    robot1 = result["robots"]["robot1"]  # type: ignore[index]
    print(f"cut during a run: robot1 halted: {robot1['halt_reason']}")
    assert robot1["halted"] and "banana" in delivered(result) and "apple" not in delivered(result)


def test_a_router_restart_is_survived(spread: Spread) -> None:
    os.kill(spread.fleet.pid("router"), signal.SIGKILL)
    time.sleep(1.0)
    spread.router()
    wait_session(spread.fleet.endpoint)
    back = asyncio.run(wait_live(spread.fleet.endpoint, spread.fleet.name,
                                 lambda live: live == ["robot1", "robot2"], timeout=30.0))
    print(f"router restart: both robots back {back:.2f} s after it restarted")
    result = spread.run()
    assert result["success"] and delivered(result) == ["apple", "banana"]


def test_the_world_killed_in_its_namespace_is_reported_as_the_world(spread: Spread) -> None:
    os.kill(spread.fleet.pid("world"), signal.SIGKILL)
    out = spread.run()
    reasons = [t["halt_reason"] or "" for t in out["robots"].values()]  # type: ignore[attr-defined]
    assert reasons and all("the simulated world does not answer" in r for r in reasons)
    assert not delivered(out)
