"""The hub is its own process: the world can die as the world, routers can be redundant."""

from __future__ import annotations

import asyncio
import os
import signal
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from routed import RoutedFleet, fleet_name, started, user_config, wait_live, watch_live

from onsite.fleet.run.coordinator import Fleet, run_fleet
from onsite.fleet.wire.discovery import live_robots
from onsite.fleet.wire.session import Bridge, Endpoints, close_session, open_session
from onsite.planning.planners.registry import make_planner

DEMO = "Could you please find an apple and a banana?"


@pytest.fixture
def routed(tmp_path: Path) -> Iterator[RoutedFleet]:
    yield from started(tmp_path, fleet_name(tmp_path), ["robot1", "robot2"])


def options(fleet: RoutedFleet, endpoint: str | None = None) -> Fleet:
    where = Endpoints(connect=tuple((endpoint or fleet.endpoint).split(",")))
    return Fleet(endpoints=where, name=fleet.name, wait=2)


def test_killing_the_world_is_reported_as_the_world_and_the_robots_stay_live(routed: RoutedFleet) -> None:
    os.kill(routed.pid("world"), signal.SIGKILL)
    result = run_fleet(DEMO, make_planner("grounded"), options(routed))
    assert not result.delivered and sorted(result.halted) == ["robot1", "robot2"]
    for trace in result.robots.values():
        assert "the simulated world does not answer" in (trace.halt_reason or "")
        assert "liveliness" not in (trace.halt_reason or "")
    assert asyncio.run(_live(routed.endpoint, routed.name)) == ["robot1", "robot2"]


async def _live(endpoint: str, fleet: str) -> list[str]:
    session = open_session(Endpoints(connect=(endpoint,)))
    try:
        return await live_robots(Bridge(session, asyncio.get_running_loop()), fleet)
    finally:
        close_session(session)


def test_a_robot_stays_reachable_when_one_of_two_routers_dies(tmp_path: Path) -> None:
    for fleet in started(tmp_path, fleet_name(tmp_path), ["robot1", "robot2"], routers=2):
        os.kill(fleet.pid("router0"), signal.SIGKILL)  # every process connected to the first
        killed = time.monotonic()
        seen = asyncio.run(watch_live(fleet.listens[1], fleet.name, killed + 4.0))
        both = ["robot1", "robot2"]
        assert seen[-1][1] == both
        back = max((t - killed for t, live in seen if live != both), default=0.0)
        print(f"robots missing through the second router until {back:.2f} s after the first died")
        result = run_fleet(DEMO, make_planner("grounded"), options(fleet, fleet.listens[1]))
        assert result.delivered == ["apple", "banana"] and not result.halted


def test_a_stopped_robot_on_a_users_zenoh_config_is_dropped_by_onsites_lease(
        tmp_path: Path) -> None:
    for fleet in started(tmp_path, fleet_name(tmp_path), []):
        config = user_config(tmp_path / "robot.json", fleet.endpoint, lease_ms=20000, multicast=True)
        fleet.robot("robot1", "--zenoh-config", str(config))
        fleet.wait(["robot1"])
        os.kill(fleet.pid("robot1"), signal.SIGSTOP)
        gone = asyncio.run(wait_live(fleet.endpoint, fleet.name, lambda live: not live, timeout=15.0))
        print(f"stopped robot on a config with a 20 s lease dropped after {gone:.2f} s")
        assert gone < 6.0  # onsite's 2 s lease, not the file's 20 s
        os.kill(fleet.pid("robot1"), signal.SIGCONT)
        log = next(log for r, _, log in fleet.procs if r == "robot1").read_text()
        warnings = [line for line in log.splitlines() if "liveness settings replace yours" in line]
        assert len(warnings) == 1 and "lease 20000 -> 2000" in warnings[0]
        assert "scouting/multicast/enabled true -> false" in warnings[0]
