"""Fleets whose hub is a router process of its own (``onsite fleet router``), for the tests."""

from __future__ import annotations

import asyncio
import json
import subprocess
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

from fleetproc import LocalFleet, free_port, make_fleet

from onsite.fleet.wire.discovery import live_robots
from onsite.fleet.wire.session import Bridge, Endpoints, close_session, open_session, split_endpoints


@dataclass
class RoutedFleet(LocalFleet):  # type: ignore[misc]  # fleetproc is found at run time only
    """A test fleet behind its own router(s): ``endpoint`` may list several, comma-separated."""

    listens: list[str] = field(default_factory=list)

    def router(self, i: int = 0, *extra: str) -> subprocess.Popen[bytes]:
        """Start router ``i`` on its endpoint, meshed with the routers before it."""
        peers = [a for e in self.listens[:i] for a in ("--connect", e)]
        proc: subprocess.Popen[bytes] = self.start(f"router{i}", "fleet", "router", "--listen",
                                                   self.listens[i], *peers, *extra)
        return proc

    def world(self) -> subprocess.Popen[bytes]:
        proc: subprocess.Popen[bytes] = self.start("world", "fleet", "world", "--fleet-name", self.name,
                                                   "--connect", self.endpoint)
        return proc

    def wait_router(self, i: int = 0, timeout: float = 60.0) -> None:
        """Wait until router ``i`` accepts sessions."""
        wait_session(self.listens[i], timeout)


def wait_session(endpoint: str, timeout: float = 60.0) -> None:
    """Open and close a session to ``endpoint``, retrying until it accepts."""
    until = time.monotonic() + timeout
    while True:
        try:
            close_session(open_session(Endpoints(connect=(endpoint,))))
            return
        except Exception:
            if time.monotonic() > until:
                raise
            time.sleep(0.2)


def routed_fleet(tmp: Path, name: str, routers: int = 1) -> RoutedFleet:
    base = make_fleet(tmp, name)
    listens = [f"tcp/127.0.0.1:{free_port()}" for _ in range(routers)]
    return RoutedFleet(name=base.name, endpoint=",".join(listens), logs=base.logs, env=base.env,
                       listens=listens)


def started(tmp: Path, name: str, robots: list[str], routers: int = 1) -> Iterator[RoutedFleet]:
    """A routed fleet with its world and ``robots`` live; every process killed at the end."""
    fleet = routed_fleet(tmp, name, routers)
    try:
        for i in range(routers):
            fleet.router(i)
            fleet.wait_router(i)
        fleet.world()
        for r in robots:
            fleet.robot(r)
        fleet.wait(robots)
        yield fleet
    finally:
        fleet.stop()


async def watch_live(endpoint: str, fleet: str, until: float) -> list[tuple[float, list[str]]]:
    """The live robots seen through ``endpoint`` every 0.1 s until ``until`` (monotonic)."""
    session = open_session(Endpoints(connect=split_endpoints([endpoint])))
    bridge, seen = Bridge(session, asyncio.get_running_loop()), []
    try:
        while time.monotonic() < until:
            seen.append((time.monotonic(), await live_robots(bridge, fleet, timeout=0.3)))
            await asyncio.sleep(0.1)
    finally:
        bridge.close()
        close_session(session)
    return seen


async def wait_live(endpoint: str, fleet: str, done: Callable[[list[str]], bool],
                    timeout: float) -> float:
    """Seconds until the live robots seen through ``endpoint`` satisfy ``done`` (polled every 0.1 s)."""
    began = time.monotonic()
    session = open_session(Endpoints(connect=split_endpoints([endpoint])))
    bridge = Bridge(session, asyncio.get_running_loop())
    try:
        while not done(await live_robots(bridge, fleet, timeout=0.3)):
            if time.monotonic() - began > timeout:
                raise AssertionError(f"the live robots did not change as expected within {timeout:g} s")
            await asyncio.sleep(0.1)
        return time.monotonic() - began
    finally:
        bridge.close()
        close_session(session)


def user_config(path: Path, endpoint: str, lease_ms: int, multicast: bool | None = None) -> Path:
    """A user's Zenoh client file (JSON is JSON5) with its own lease and, maybe, multicast."""
    conf: dict[str, object] = {"mode": "client", "connect": {"endpoints": [endpoint]},
                               "transport": {"link": {"tx": {"lease": lease_ms}}}}
    if multicast is not None:
        conf["scouting"] = {"multicast": {"enabled": multicast}}
    path.write_text(json.dumps(conf))
    return path


def fleet_name(tmp: Path) -> str:
    return "r" + tmp.name[-8:].replace("_", "")

