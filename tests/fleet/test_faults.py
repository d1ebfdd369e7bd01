"""Faults on a real fleet: a robot killed, hung or duplicated is detected, never hung on."""

from __future__ import annotations

import asyncio
import os
import signal
from collections.abc import Callable
from typing import Any

from fleetproc import LocalFleet

from onsite.fleet.run.coordinator import Fleet, arun_fleet, run_fleet
from onsite.fleet.wire.protocol import StepEvent, robot_key
from onsite.fleet.wire.session import Bridge, Endpoints, close_session, open_session, text
from onsite.pipeline import RunResult
from onsite.planning.planners.registry import make_planner
from onsite.runs import DeadlinePolicy

DEMO = "Could you please find an apple and a banana?"


def options(fleet: LocalFleet, **kw: Any) -> Fleet:
    kw.setdefault("wait", 2)
    return Fleet(endpoints=Endpoints(connect=(fleet.endpoint,)), name=fleet.name, **kw)


async def run_and_strike(fleet: LocalFleet, robot: str, when: Callable[[StepEvent], bool],
                         sig: signal.Signals, deadline: DeadlinePolicy | None = None,
                         **kw: Any) -> RunResult:
    """Run the demo; send ``sig`` to ``robot``'s process at its first event matching ``when``."""
    session = open_session(Endpoints(connect=(fleet.endpoint,)))
    bridge, pid = Bridge(session, asyncio.get_running_loop()), fleet.pid(robot)
    struck: list[StepEvent] = []

    def on_event(sample: Any) -> None:
        event = StepEvent.model_validate_json(text(sample.payload))
        if not struck and when(event):
            os.kill(pid, sig)
            struck.append(event)

    bridge.subscribe(robot_key(fleet.name, robot, "events"), on_event)
    try:
        result = await asyncio.wait_for(arun_fleet(DEMO, make_planner("grounded"), options(fleet, **kw),
                                                   deadline=deadline), timeout=120)
    finally:
        bridge.close()
        close_session(session)
    assert struck, f"{robot} never reached the moment to strike"
    return result


def picked(event: StepEvent) -> bool:
    done = event.phase == "finished" and event.call.skill == "pick"
    return done and bool(event.outcome and event.outcome.ok)


def test_sigkill_after_first_pick_reports_the_object_lost_and_the_robot_may_come_back(
        new_fleet: LocalFleet) -> None:
    new_fleet.world()
    new_fleet.robot("robot1")
    new_fleet.robot("robot2")
    new_fleet.wait(["robot1", "robot2"])
    result = asyncio.run(run_and_strike(new_fleet, "robot1", picked, signal.SIGKILL))
    robot1 = result.robots["robot1"]
    assert robot1.halted and "liveliness" in (robot1.halt_reason or "")
    assert result.delivered == ["banana"] and "apple" in result.undelivered
    assert any(n.startswith("apple: lost in transit") for n in result.notes)
    apple = next(r for r in result.results if r.object == "apple")
    assert apple.status != "delivered" and "lost in transit" in (apple.reason or "")

    new_fleet.robot("robot1")  # it comes back and takes new work
    new_fleet.wait(["robot1", "robot2"])
    again = run_fleet("Please find an orange", make_planner("grounded"), options(new_fleet))
    assert again.delivered == ["orange"] and not again.robots["robot1"].halted
    assert again.allocation["s1"].robot == "robot1"


def test_sigstop_lets_the_call_deadline_fire_and_the_run_end(new_fleet: LocalFleet) -> None:
    new_fleet.world()
    new_fleet.robot("robot1")
    new_fleet.wait(["robot1"])
    started = lambda e: e.phase == "started"  # noqa: E731
    result = asyncio.run(run_and_strike(new_fleet, "robot1", started, signal.SIGSTOP, wait=1,
                                        deadline=DeadlinePolicy(margin=0.3)))
    robot1 = result.robots["robot1"]
    assert robot1.halted and "no answer within" in (robot1.halt_reason or "")
    assert len(robot1.steps) == 1 and result.halted == ["robot1"] and not result.delivered


def test_a_second_robot_with_the_same_id_is_refused(demo_fleet: LocalFleet) -> None:
    twin = demo_fleet.robot("robot1")
    assert twin.wait(timeout=60) == 2
    log = next(log for r, p, log in demo_fleet.procs if p is twin).read_text()
    assert "robot robot1 is already live on fleet demo" in log
    assert "Traceback" not in log
