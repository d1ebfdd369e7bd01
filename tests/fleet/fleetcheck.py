"""What the tests ask a live fleet: the world's state, who is live, steps run in process; a
coordinator process, and a signal sent to it when a skill starts."""

from __future__ import annotations

import asyncio
import os
import signal
import subprocess
import sys
import time
from typing import Any

from fleetproc import LocalFleet

from onsite.fleet.wire.discovery import live_robots
from onsite.fleet.wire.protocol import StepEvent, WorldState, robot_key
from onsite.fleet.wire.session import Bridge, Endpoints, close_session, open_session, text
from onsite.fleet.world.world_process import world_state
from onsite.knowledge_sets import resolve_knowledge
from onsite.pipeline import RunResult, run_simulated
from onsite.planning.planners.registry import make_planner
from onsite.scenario import load_scenario

DEMO = "Could you please find an apple and a banana?"


async def _with_bridge(endpoint: str, fn):  # type: ignore[no-untyped-def]
    session = open_session(Endpoints(connect=(endpoint,)))
    try:
        return await fn(Bridge(session, asyncio.get_running_loop()))
    finally:
        close_session(session)


def state(fleet: LocalFleet) -> WorldState:
    """The world's ground truth now."""
    got = asyncio.run(_with_bridge(fleet.endpoint, lambda b: world_state(b, fleet.name)))
    assert isinstance(got, WorldState), "the world did not answer"
    return got


def live(fleet: LocalFleet) -> list[str]:
    return list(asyncio.run(_with_bridge(fleet.endpoint, lambda b: live_robots(b, fleet.name))))


def wait_until(check, timeout: float = 30.0, what: str = "") -> None:  # type: ignore[no-untyped-def]
    until = time.monotonic() + timeout
    while not check():
        assert time.monotonic() < until, f"timed out waiting for {what}"
        time.sleep(0.1)


def in_process() -> RunResult:
    sc = load_scenario("paper_house")
    return run_simulated(DEMO, sc, resolve_knowledge("paper_tables", sc), make_planner("grounded"))


def steps(result: RunResult) -> int:
    return sum(len(t.steps) for t in result.robots.values())


def coordinator(fleet: LocalFleet, *args: str) -> subprocess.Popen[str]:
    return subprocess.Popen(
        [sys.executable, "-m", "onsite", "run", *args, "--planner", "grounded", "--fleet",
         "--connect", fleet.endpoint, "--fleet-name", fleet.name, "--wait-robots", "robot1,robot2",
         "--json"], stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=fleet.env)


async def strike_at(fleet: LocalFleet, proc: subprocess.Popen[str], skill: str,
                    sig: signal.Signals | None) -> None:
    """Send ``sig`` to the coordinator when a robot starts its first ``skill`` (None: only wait
    for that)."""
    session = open_session(Endpoints(connect=(fleet.endpoint,)))
    bridge, struck = Bridge(session, asyncio.get_running_loop()), asyncio.Event()

    def on_event(sample: Any) -> None:
        event = StepEvent.model_validate_json(text(sample.payload))
        if not struck.is_set() and event.phase == "started" and event.call.skill == skill:
            if sig is not None:
                os.kill(proc.pid, sig)
            struck.set()

    bridge.subscribe(robot_key(fleet.name, "*", "events"), on_event)
    try:
        await asyncio.wait_for(struck.wait(), timeout=90)
    finally:
        bridge.close()
        close_session(session)
