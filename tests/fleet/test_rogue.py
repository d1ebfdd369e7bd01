"""An open fleet (no credentials) defends its coordinator: a rogue second responder is an alarm,
not a success; malformed answers are one line; a bare token blocks nobody; only the owner resets."""

from __future__ import annotations

import asyncio
import json
import logging
import subprocess
import sys
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

import pytest
from fleetcheck import state
from fleetproc import LocalFleet

from onsite.core.skills import Outcome, Skill
from onsite.errors import UsageError
from onsite.fleet.run.coordinator import Fleet, run_fleet
from onsite.fleet.security.owner import NOT_OWNER, reset_world
from onsite.fleet.wire.protocol import (
    CancelRequest,
    ExecuteReply,
    ExecuteRequest,
    StepEvent,
    alive_key,
    robot_key,
    world_key,
)
from onsite.fleet.wire.session import Bridge, Endpoints, close_session, open_session, text
from onsite.planning.planners.registry import make_planner

DEMO = "Could you please find an apple and a banana?"


@contextmanager
def rogue(fleet: LocalFleet, answers: dict[str, Any], tokens: tuple[str, ...] = ()) -> Iterator[Any]:
    """A plain Zenoh session with no credentials: a queryable per key (answering what
    ``answers[key]`` makes of the query) and liveliness tokens for ``tokens``."""
    session = open_session(Endpoints(connect=(fleet.endpoint,)))
    declared: list[Any] = [session.liveliness().declare_token(alive_key(fleet.name, r, "rogue"))
                           for r in tokens]
    for key, answer in answers.items():
        def serve(query: Any, key: str = key, answer: Any = answer) -> None:
            query.reply(key, answer(text(query.payload)))
        declared.append(session.declare_queryable(key, serve))
    try:
        yield session
    finally:
        for item in declared:
            item.undeclare()
        close_session(session)


def forged_success(payload: str) -> str:
    request = ExecuteRequest.model_validate_json(payload)
    return ExecuteReply(id=request.id, outcome=Outcome.success(1.0), started=0, ended=1).model_dump_json()


def options(fleet: LocalFleet, **kw: Any) -> Fleet:
    return Fleet(endpoints=Endpoints(connect=(fleet.endpoint,)), name=fleet.name, **kw)


def test_a_rogue_second_responder_for_robot1_is_an_alarm_not_a_success(
        fresh_world: LocalFleet, caplog: pytest.LogCaptureFixture) -> None:
    with rogue(fresh_world, {robot_key(fresh_world.name, "robot1", "execute"): forged_success}), \
            caplog.at_level(logging.WARNING):
        result = run_fleet(DEMO, make_planner("grounded"), options(fresh_world, wait=2))
    truth = state(fresh_world)
    assert set(result.delivered) <= set(truth.delivered)  # nothing reported that did not happen
    assert not result.success and "robot1" in result.halted
    assert "ALARM" in (result.robots["robot1"].halt_reason or "")
    alarms = [r.getMessage() for r in caplog.records if "responders answered call" in r.getMessage()]
    assert alarms and "one robot id, one responder" in alarms[0]


def test_a_bare_rogue_token_and_a_malformed_robot_do_not_block_a_run(
        fresh_world: LocalFleet, caplog: pytest.LogCaptureFixture) -> None:
    garbage = {robot_key(fresh_world.name, "robot7", leaf): (lambda _: "{not json")
               for leaf in ("info", "knowledge", "status")}
    with rogue(fresh_world, garbage, tokens=("ghost", "robot7")), caplog.at_level(logging.WARNING):
        result = run_fleet(DEMO, make_planner("grounded"), options(fresh_world))
    assert result.success and result.delivered == ["apple", "banana"]
    assert sorted(result.robots) == ["robot1", "robot2"]
    lines = [r.getMessage() for r in caplog.records]
    assert any("malformed answer from robot robot7" in m for m in lines)
    assert any("ghost" in m and "left out of this run" in m for m in lines)


def test_fleet_status_with_a_malformed_robot_says_one_line_and_no_traceback(
        demo_fleet: LocalFleet) -> None:
    garbage = {robot_key(demo_fleet.name, "robot7", leaf): (lambda _: "[1, 2")
               for leaf in ("info", "status")}
    with rogue(demo_fleet, garbage, tokens=("robot7",)):
        out = subprocess.run([sys.executable, "-m", "onsite", "fleet", "status", "--fleet-name",
                              demo_fleet.name, "--connect", demo_fleet.endpoint, "--json"],
                             capture_output=True, text=True, env=demo_fleet.env, timeout=60)
    assert out.returncode == 0 and "Traceback" not in out.stderr
    malformed = [m for m in out.stderr.splitlines() if "malformed" in m]
    assert len(malformed) == 2 and all("robot7" in m for m in malformed)  # info and status
    rows = {r["robot"]: r for r in json.loads(out.stdout)}
    assert {"robot1", "robot2"} <= set(rows) and rows["robot7"]["backend"] == "?"  # listed, unknown


async def _reset_as_rogue(fleet: LocalFleet) -> list[str]:
    session = open_session(Endpoints(connect=(fleet.endpoint,)))
    try:
        bridge, errors = Bridge(session, asyncio.get_running_loop()), list[str]()
        assert not await bridge.get(world_key(fleet.name, "reset"), errors=errors)
        with pytest.raises(UsageError, match="refused the reset"):
            await reset_world(bridge, fleet.name)  # this test's cache holds no token of that fleet
        return errors
    finally:
        close_session(session)


def test_only_the_fleets_owner_resets_the_world(fresh_world: LocalFleet) -> None:
    run_fleet(DEMO, make_planner("grounded"), options(fresh_world, wait=2))
    assert sorted(state(fresh_world).delivered) == ["apple", "banana"]
    assert asyncio.run(_reset_as_rogue(fresh_world)) == [NOT_OWNER]
    assert sorted(state(fresh_world).delivered) == ["apple", "banana"]  # the rogue reset nothing
    fresh_world.reset_world()  # the owner's token
    assert state(fresh_world).delivered == []


def test_a_call_cancelled_by_a_rogue_is_an_alarm(fresh_world: LocalFleet,
                                                 caplog: pytest.LogCaptureFixture) -> None:
    """An open fleet lets anyone who reads the step events cancel a call: the coordinator, which
    did not ask, says so in one line and the step's reason names it."""
    session = open_session(Endpoints(connect=(fresh_world.endpoint,)))
    cancel_key = robot_key(fresh_world.name, "robot1", "cancel")

    def on_event(sample: Any) -> None:
        event = StepEvent.model_validate_json(text(sample.payload))
        if event.phase == "started" and event.call.skill is Skill.PICK:
            session.put(cancel_key, CancelRequest(id=event.id).model_dump_json())

    subscriber: Any = session.declare_subscriber(robot_key(fresh_world.name, "robot1", "events"),
                                                 on_event)
    try:
        with caplog.at_level(logging.WARNING):
            result = run_fleet(DEMO, make_planner("grounded"), options(fresh_world, wait=2))
    finally:
        subscriber.undeclare()
        close_session(session)
    picks = [s for s in result.robots["robot1"].steps if s.skill is Skill.PICK]
    failed = [s for s in picks if s.outcome == "failed"]
    assert failed and all(s.reason and s.reason.startswith("ALARM: call")
                         and "other than this coordinator" in s.reason
                         for s in failed)
    alarms = [r.getMessage() for r in caplog.records if "cancelled by a process" in r.getMessage()]
    assert alarms and all("\n" not in m for m in alarms)
