"""Direct links: a plain fleet on one machine links its processes to each other (Zenoh's peer
mode), so a call is one hop, not two through the router; anything else goes through the router."""

from __future__ import annotations

import asyncio
import json
import os
import signal
from pathlib import Path

import pytest
from fleetproc import free_port
from routed import RoutedFleet, fleet_name, routed_fleet

from onsite.errors import UsageError
from onsite.fleet.manage.launcher import fleet_links
from onsite.fleet.run.coordinator import Fleet, run_fleet
from onsite.fleet.wire.session import (
    DIRECT_MAX_ROBOTS,
    Bridge,
    Endpoints,
    Links,
    close_session,
    facing,
    on_loopback,
    open_session,
    zenoh_config,
)
from onsite.planning.planners.registry import make_planner
from onsite.runs import Plan, RunHooks
from onsite.runs.result import PlanHook

DEMO = "Could you please find an apple and a banana?"


def test_auto_links_directly_only_a_small_plain_fleet_on_loopback() -> None:
    assert fleet_links("auto", "tcp/127.0.0.1:7447", False, 2) == "direct"
    assert fleet_links("auto", "tcp/127.0.0.1:7447,tcp/[::1]:7448", False, 2) == "direct"
    assert fleet_links("auto", "tcp/127.0.0.1:7447", False, DIRECT_MAX_ROBOTS + 1) == "hub"
    assert fleet_links("auto", "tcp/10.0.0.1:7447", False, 2) == "hub"  # other machines: the router
    assert fleet_links("auto", "tls/127.0.0.1:7447", True, 2) == "hub"  # its ACL sees every message
    assert fleet_links("direct", "tcp/10.0.0.1:7447", False, 50) == "direct"  # the user's choice
    with pytest.raises(UsageError, match="secure fleet links through its router"):
        fleet_links("direct", "tls/127.0.0.1:7447", True, 2)


def test_loopback_and_the_address_a_peer_listens_on() -> None:
    assert on_loopback(("tcp/127.0.0.1:7447", "tcp/localhost:7448", "tcp/[::1]:7449"))
    assert not on_loopback(("tcp/127.0.0.1:7447", "tcp/192.168.1.4:7447"))
    assert not on_loopback(())
    assert facing(("tcp/127.0.0.1:7447", "tcp/127.0.0.1:7448")) == ["tcp/127.0.0.1:0"]


def _conf(where: Endpoints) -> dict[str, object]:
    conf = zenoh_config(where)
    return {k: json.loads(conf.get_json(k)) for k in ("mode", "listen/endpoints")}


def test_a_direct_process_is_a_peer_listening_where_the_router_is_reached(tmp_path: Path) -> None:
    direct = _conf(Endpoints(connect=("tcp/127.0.0.1:7447",), links="direct"))
    assert direct == {"mode": "peer", "listen/endpoints": ["tcp/127.0.0.1:0"]}
    hub = _conf(Endpoints(connect=("tcp/127.0.0.1:7447",)))
    assert hub == {"mode": "client", "listen/endpoints": []}
    user = tmp_path / "client.json5"
    user.write_text(json.dumps({"mode": "client", "connect": {"endpoints": ["tcp/127.0.0.1:7447"]}}))
    assert _conf(Endpoints(config_file=user, links="direct"))["mode"] == "client"  # the file's own


@pytest.mark.parametrize("links", ["direct", "hub"])
def test_a_directly_linked_fleet_finishes_its_run_when_the_router_dies(tmp_path: Path,
                                                                     links: Links) -> None:
    """The router is killed once the plan is made: linked directly, every call still arrives;
    through the router (the control), the robots are lost with it."""
    fleet = routed_fleet(tmp_path, fleet_name(tmp_path))
    extra = ("--links", links)
    try:
        fleet.router(0)
        fleet.wait_router(0)
        fleet.start("world", "fleet", "world", "--fleet-name", fleet.name, "--connect",
                    fleet.endpoint, *extra)
        for r in ("robot1", "robot2"):
            fleet.robot(r, *extra)
        fleet.wait(["robot1", "robot2"])
        result = run_fleet(DEMO, make_planner("grounded"), Fleet(
            endpoints=Endpoints(connect=(fleet.endpoint,), links=links), name=fleet.name, wait=2),
            hooks=RunHooks(plan=_kill_router_once(fleet)))
    finally:
        fleet.stop()
    if links == "direct":
        assert result.success and sorted(result.delivered) == ["apple", "banana"]
        assert not result.halted
    else:
        assert not result.success and result.halted


def _kill_router_once(fleet: RoutedFleet) -> PlanHook:
    def kill(plan: Plan) -> None:
        router = next(p for r, p, _ in fleet.procs if r == "router0")
        if router.poll() is None:
            os.kill(router.pid, signal.SIGKILL)
            router.wait(timeout=10)
    return kill


def test_a_robot_through_the_router_joins_a_directly_linked_fleet(tmp_path: Path) -> None:
    """A robot started by hand (``robot serve``, through the router by default) beside a fleet
    that ``fleet up`` linked directly: the router carries its messages to the peers."""
    fleet = routed_fleet(tmp_path, fleet_name(tmp_path))
    try:
        fleet.router(0)
        fleet.wait_router(0)
        fleet.start("world", "fleet", "world", "--fleet-name", fleet.name, "--connect",
                    fleet.endpoint, "--links", "direct")
        fleet.robot("robot1", "--links", "direct")
        fleet.robot("robot2")  # a client of the router
        fleet.wait(["robot1", "robot2"])
        result = run_fleet(DEMO, make_planner("grounded"), Fleet(
            endpoints=Endpoints(connect=(fleet.endpoint,), links="direct"), name=fleet.name, wait=2))
    finally:
        fleet.stop()
    assert result.success and sorted(result.delivered) == ["apple", "banana"]
    assert all(trace.steps for trace in result.robots.values())  # both robots worked


async def _links(endpoint: str, direct: bool, unknown: str) -> tuple[set[str], set[str]]:
    """Two peers meet through a router; what the first one's bridge still misses of the second,
    and of a process that does not exist."""
    router = open_session(Endpoints(listen=(endpoint,)))
    first, second = (open_session(Endpoints(connect=(endpoint,), links="direct" if direct else "hub"))
                     for _ in range(2))
    try:
        bridge = Bridge(first, asyncio.get_running_loop(), direct=direct)
        return (await bridge.linked({str(second.zid())}, timeout=10.0),
                await bridge.linked({unknown}, timeout=0.2))
    finally:
        for session in (first, second, router):
            close_session(session)


def test_a_direct_session_waits_for_its_link_to_a_peer() -> None:
    """Peers link to each other by the router's gossip, a moment after they meet: ``linked``
    waits for that link and names a process it never links to; through the hub it waits for
    nothing."""
    unknown = "1" * 32
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    assert asyncio.run(_links(endpoint, True, unknown)) == (set(), {unknown})
    assert asyncio.run(_links(f"tcp/127.0.0.1:{free_port()}", False, unknown)) == (set(), set())
