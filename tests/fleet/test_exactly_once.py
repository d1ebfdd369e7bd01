"""Exactly once on a real fleet: a call id runs once, a stale incarnation is fenced, a robot
left running beside its replacement never runs a call twice."""

from __future__ import annotations

import asyncio
import os
import signal

from fleetcheck import DEMO, in_process, live, state, steps, wait_until
from fleetproc import LocalFleet

from onsite.core.skills import Skill, SkillCall
from onsite.fleet.run.coordinator import Fleet, run_fleet
from onsite.fleet.wire.discovery import query_robots, wait_for_robots
from onsite.fleet.wire.protocol import ExecuteReply, ExecuteRequest, new_call_id, robot_key
from onsite.fleet.wire.session import Bridge, Endpoints, close_session, open_session
from onsite.planning.planners.registry import make_planner


async def send_twice(fleet: LocalFleet) -> tuple[ExecuteReply, ExecuteReply, ExecuteReply]:
    session = open_session(Endpoints(connect=(fleet.endpoint,)))
    bridge = Bridge(session, asyncio.get_running_loop())
    try:
        await wait_for_robots(bridge, fleet.name, ["robot1"])
        inc = (await query_robots(bridge, fleet.name, ["robot1"]))["robot1"][0].incarnation
        key = robot_key(fleet.name, "robot1", "execute")
        call = SkillCall(skill=Skill.NAVIGATION, argument="kitchen")
        request = ExecuteRequest(id=new_call_id(), call=call, incarnation=inc).model_dump_json()
        first, again = [ExecuteReply.model_validate_json((await bridge.get(key, payload=request))[0][1])
                        for _ in range(2)]
        stale = ExecuteRequest(id=new_call_id(), call=call, incarnation="0" * 27).model_dump_json()
        refused = ExecuteReply.model_validate_json((await bridge.get(key, payload=stale))[0][1])
        return first, again, refused
    finally:
        close_session(session)


def test_a_call_id_sent_twice_runs_once_and_a_stale_incarnation_is_refused(fresh_world: LocalFleet) -> None:
    applied = state(fresh_world).applied.get("robot1", 0)
    first, again, refused = asyncio.run(send_twice(fresh_world))
    assert first.outcome.ok and again == first  # the recorded reply, not a second run
    assert state(fresh_world).applied["robot1"] == applied + 1
    assert refused.outcome.halted and "refused: call for incarnation" in (refused.outcome.reason or "")


def test_a_robot_left_running_beside_its_replacement_never_runs_a_call_twice(
        new_fleet: LocalFleet) -> None:
    new_fleet.world()
    old = new_fleet.robot("robot1")
    new_fleet.robot("robot2")
    new_fleet.wait(["robot1", "robot2"])
    os.kill(old.pid, signal.SIGSTOP)  # cut off: its token drops after the lease
    try:
        wait_until(lambda: "robot1" not in live(new_fleet), what="the stopped robot1 to drop")
        new_fleet.robot("robot1")  # the replacement starts (the old one is not live)
        new_fleet.wait(["robot1", "robot2"])
    finally:
        os.kill(old.pid, signal.SIGCONT)  # the old one comes back and meets its replacement
    assert old.wait(timeout=30) == 0  # fenced: it left the fleet by itself
    log = next(log for _, p, log in new_fleet.procs if p is old).read_text()
    assert "fenced" in log and "two live incarnations" in log
    result = run_fleet(DEMO, make_planner("grounded"), Fleet(
        endpoints=Endpoints(connect=(new_fleet.endpoint,)), name=new_fleet.name, wait=2))
    world = state(new_fleet)
    assert result.success and result.delivered == ["apple", "banana"]
    assert sum(world.calls.values()) == sum(world.applied.values()) == steps(result) == steps(in_process())
