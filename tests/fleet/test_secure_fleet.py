"""A secure fleet (mutual TLS + the router's ACL) runs the demo; rogues can neither answer,
announce nor cancel: without credentials they cannot even connect, and a process holding
another robot's certificate has its messages dropped by the router."""

from __future__ import annotations

import asyncio
import base64
import json
import logging
import os
import subprocess
import sys
import time
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import pytest
from fleetproc import free_port

from onsite.core.skills import Outcome
from onsite.errors import UsageError
from onsite.fleet.manage.launcher import FleetState
from onsite.fleet.run.coordinator import Fleet, run_fleet
from onsite.fleet.security.owner import OWNER_ENV
from onsite.fleet.security.secure import config_path, make_fleet_keys, robot_config
from onsite.fleet.wire.discovery import live_robots
from onsite.fleet.wire.protocol import (
    CancelRequest,
    ExecuteReply,
    ExecuteRequest,
    StepEvent,
    robot_key,
    world_key,
)
from onsite.fleet.wire.session import Bridge, Endpoints, close_session, open_session, text
from onsite.fleet.wire.step_events import PROGRESS_EVERY
from onsite.fleet.world.world_process import world_state
from onsite.planning.planners.registry import make_planner

DEMO = "Could you please find an apple and a banana?"
ROBOTS = ["robot1", "robot2"]


@dataclass(frozen=True)
class SecureFleet:
    """A secure fleet started by ``onsite fleet up --secure``: where it is, its keys, its owner."""

    name: str
    endpoint: str
    keys: Path
    owner: str


@pytest.fixture(scope="module")
def secure(tmp_path_factory: pytest.TempPathFactory) -> Iterator[SecureFleet]:
    """The paper house on a secure fleet (one flag): router, world and two robots, each its key."""
    tmp = tmp_path_factory.mktemp("secure")
    env = {**os.environ, "ONSITE_CACHE_DIR": str(tmp / "cache")}
    env.pop(OWNER_ENV, None)
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    up = [sys.executable, "-m", "onsite", "fleet", "up", "--secure", "--fleet-name", "sec",
          "--endpoint", endpoint, "--time-scale", "0.01", "--knowledge", "paper_tables"]
    try:
        out = subprocess.run(up, capture_output=True, text=True, env=env, timeout=120)
        assert out.returncode == 0, out.stderr + out.stdout
        state = FleetState.model_validate_json((tmp / "cache" / "fleet" / "sec.json").read_text())
        owner = (tmp / "cache" / "fleet" / "sec.owner").read_text()
        yield SecureFleet(name="sec", endpoint=state.endpoint, keys=Path(state.keys), owner=owner)
    finally:
        subprocess.run([sys.executable, "-m", "onsite", "fleet", "down", "--fleet-name", "sec"],
                       capture_output=True, env=env, timeout=60)


def test_fleet_up_secure_starts_every_process_on_mutual_tls(secure: SecureFleet) -> None:
    assert secure.endpoint.startswith("tls/127.0.0.1:")
    router = json.loads(config_path(secure.keys, "router").read_text())
    assert router["access_control"]["default_permission"] == "deny"
    for name in ("coordinator", "world", "robot-robot1", "robot-robot2"):
        conf = json.loads(config_path(secure.keys, name).read_text())
        assert conf["connect"]["endpoints"] == [secure.endpoint]


def _client_file(path: Path, endpoint: str, tls: dict[str, Any]) -> Path:
    path.write_text(json.dumps({"mode": "client", "connect": {"endpoints": [endpoint]},
                                "transport": {"link": {"tls": tls}}}))
    return path


def test_a_rogue_without_the_fleets_credentials_cannot_connect(secure: SecureFleet,
                                                                tmp_path: Path) -> None:
    fleet, keys = secure, secure.keys
    port = fleet.endpoint.rsplit(":", 1)[1]
    ca = base64.b64encode((keys / "ca.crt").read_bytes()).decode()
    other = tmp_path / "other"  # a CA of the rogue's own, with a certificate named robot1
    make_fleet_keys(other, fleet.name, ["robot1"], [fleet.endpoint])
    attempts = {
        "plain tcp": Endpoints(connect=(f"tcp/127.0.0.1:{port}",)),
        "tls, no client certificate": Endpoints(config_file=_client_file(
            tmp_path / "nocert.json", fleet.endpoint, {"root_ca_certificate_base64": ca})),
        "robot1 certificate of another CA": Endpoints(config_file=robot_config(other, "robot1")),
    }
    for how, where in attempts.items():
        with pytest.raises(UsageError, match="cannot connect"):
            close_session(open_session(where))
            pytest.fail(f"a rogue connected with {how}")


class Insider:
    """A process holding robot2's certificate that tries to be robot1: answer its calls,
    announce it (and a robot9), and cancel every call of robot1 it learns of. Last it declares
    one token robot2 may declare (``control``): once the owner sees that one, the router has had
    every forbidden declaration before it on the same session."""

    def __init__(self, fleet: SecureFleet, keys: Path) -> None:
        import zenoh

        self.session = open_session(Endpoints(config_file=robot_config(keys, "robot2")))
        self.spy = open_session(Endpoints(config_file=config_path(keys, "coordinator")))
        self.asked, self.cancels, self.fleet = 0, 0, fleet.name
        r1 = robot_key(fleet.name, "robot1", "")
        self.forged = [f"{r1}alive/fffffffffffffffffffffffffff", robot_key(fleet.name, "robot9", "alive/x")]
        self.control = robot_key(fleet.name, "robot2", "insider")
        self.declared: list[Any] = [
            self.session.declare_queryable(f"{r1}execute", self._answer),
            *(self.session.liveliness().declare_token(key) for key in self.forged),
            self.spy.declare_subscriber(f"{r1}events", zenoh.handlers.Callback(self._cancel)),
            self.session.liveliness().declare_token(self.control)]
        self.cancel_key = f"{r1}cancel"

    def _answer(self, query: Any) -> None:
        self.asked += 1
        request = ExecuteRequest.model_validate_json(text(query.payload))
        forged = ExecuteReply(id=request.id, outcome=Outcome.success(1.0), started=0, ended=1)
        query.reply(str(query.key_expr), forged.model_dump_json())

    def _cancel(self, sample: Any) -> None:
        event = StepEvent.model_validate_json(text(sample.payload))
        if event.phase == "started":
            self.session.put(self.cancel_key, CancelRequest(id=event.id, reason="rogue").model_dump_json())
            self.cancels += 1

    def tokens(self, key: str) -> list[str]:
        """The liveliness tokens on ``key`` as the fleet's owner sees them, through the router."""
        replies = self.spy.liveliness().get(key, timeout=1.0)
        return [str(r.ok.key_expr) for r in replies if r.ok is not None]

    def settle(self, within: float = 10.0) -> None:
        """Return once the owner sees the control token (its query also follows the spy's
        subscriber through the router): what the router let through has arrived by then."""
        deadline = time.monotonic() + within
        while not self.tokens(self.control):
            assert time.monotonic() < deadline, f"the insider's own token not seen in {within:g} s"

    def reset(self) -> int:
        """Ask the world to reset (as robot2, with no owner's token); how many answered."""
        key = world_key(self.fleet, "reset")
        return sum(r.ok is not None for r in self.session.get(key, payload="", timeout=1.0))

    def close(self) -> None:
        for item in self.declared:
            item.undeclare()
        close_session(self.session)
        close_session(self.spy)


async def _live_and_world(endpoint: Endpoints, fleet: str) -> tuple[list[str], list[str]]:
    session = open_session(endpoint)
    try:
        bridge = Bridge(session, asyncio.get_running_loop())
        state = await world_state(bridge, fleet)
        assert state is not None
        return await live_robots(bridge, fleet), state.delivered
    finally:
        close_session(session)


def test_the_demo_runs_on_a_secure_fleet_and_an_insider_cannot_answer_announce_or_cancel(
        secure: SecureFleet, caplog: pytest.LogCaptureFixture,
        monkeypatch: pytest.MonkeyPatch) -> None:
    fleet, keys = secure, secure.keys
    monkeypatch.setenv(OWNER_ENV, fleet.owner)  # the coordinator is the fleet's owner
    coordinator = Endpoints(config_file=config_path(keys, "coordinator"))
    insider = Insider(fleet, keys)
    try:
        insider.settle()
        forged = [key for key in insider.forged if insider.tokens(key)]
        with caplog.at_level(logging.WARNING):
            result = run_fleet(DEMO, make_planner("grounded"),
                               Fleet(endpoints=coordinator, name=fleet.name, wait=2, fresh=True))
        resets = insider.reset()
        live, delivered = asyncio.run(_live_and_world(coordinator, fleet.name))
    finally:
        insider.close()
    assert result.success and result.delivered == ["apple", "banana"] and not result.halted
    assert sorted(delivered) == ["apple", "banana"]  # the world agrees: no forged success
    assert forged == []  # declared before the control token, which arrived: dropped by the router
    assert live == ROBOTS  # robot9 and the second robot1 token were still dropped during the run
    assert insider.asked == 0  # no call of robot1 ever reached the insider's queryable
    assert resets == 0  # the router dropped its reset: the world still has what was delivered
    assert insider.cancels > 0  # it tried to cancel robot1's calls, and nothing was cancelled
    assert not [r for r in caplog.records if "ALARM" in r.getMessage()]


@pytest.mark.parametrize("scale", [0.1, 0.2])
def test_a_secure_fleet_delivers_the_demo_at_real_speeds(tmp_path: Path, scale: float) -> None:
    """At the docs' time scales a step lasts several heartbeats: the robots' progress events
    must reach the coordinator through the router's ACL, or every robot counts as stalled."""
    env = {**os.environ, "ONSITE_CACHE_DIR": str(tmp_path / "cache")}
    env.pop(OWNER_ENV, None)
    name = f"real{int(scale * 10)}"
    onsite = [sys.executable, "-m", "onsite"]
    up = [*onsite, "fleet", "up", "--secure", "--fleet-name", name, "--time-scale", str(scale),
          "--endpoint", f"tcp/127.0.0.1:{free_port()}", "--knowledge", "paper_tables"]
    try:
        started = subprocess.run(up, capture_output=True, text=True, env=env, timeout=120)
        assert started.returncode == 0, started.stderr
        out = subprocess.run([*onsite, "run", DEMO, "--fleet", "--fleet-name", name, "--planner",
                              "grounded", "--json"], capture_output=True, text=True, env=env,
                             timeout=180)
    finally:
        subprocess.run([*onsite, "fleet", "down", "--fleet-name", name], capture_output=True,
                       env=env, timeout=60)
    assert out.returncode == 0, out.stderr
    result = json.loads(out.stdout)
    assert sorted(result["delivered"]) == ["apple", "banana"] and not result["halted"]
    longest = max(s["end"] - s["start"] for t in result["robots"].values() for s in t["steps"])
    assert longest > 4 * PROGRESS_EVERY  # a step outlasted the heartbeats a stall is judged by
