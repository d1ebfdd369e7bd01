"""Fleet messages say their wire version: a message of another version is refused where it is
read, in one line naming both versions."""

from __future__ import annotations

import asyncio
import json
import logging

import pytest
from fleetproc import LocalFleet

from onsite.core.skills import OutcomeKind
from onsite.fleet.wire.protocol import WIRE_VERSION, ExecuteReply, RobotStatus, robot_key
from onsite.fleet.wire.responders import checked_answers
from onsite.fleet.wire.session import Bridge, Endpoints, close_session, open_session

OTHER = WIRE_VERSION + 1
SAID = (f"a message of fleet wire version {OTHER}; this onsite speaks version {WIRE_VERSION}: "
        "run one onsite version across the fleet")


def test_every_message_carries_the_wire_version() -> None:
    assert json.loads(RobotStatus(robot="robot1").model_dump_json())["wire"] == WIRE_VERSION
    old = RobotStatus.model_validate_json('{"robot": "robot1"}')  # before versioning: version 1
    assert old.wire == 1


def test_a_robot_of_another_version_is_left_out_in_one_line(caplog: pytest.LogCaptureFixture) -> None:
    other = json.dumps({**json.loads(RobotStatus(robot="robot2").model_dump_json()), "wire": OTHER})
    replies = [("onsite/f/robot/robot1/status", RobotStatus(robot="robot1").model_dump_json()),
               ("onsite/f/robot/robot2/status", other)]
    with caplog.at_level(logging.WARNING):
        assert list(checked_answers(replies, RobotStatus.model_validate_json)) == ["robot1"]
    [line] = [r.getMessage() for r in caplog.records if "robot2" in r.getMessage()]
    assert SAID in line and "\n" not in line


async def _execute(fleet: LocalFleet, payload: str) -> list[tuple[str, str]]:
    session = open_session(Endpoints(connect=(fleet.endpoint,)))
    try:
        bridge = Bridge(session, asyncio.get_running_loop())
        return await bridge.get(robot_key(fleet.name, "robot1", "execute"), payload=payload)
    finally:
        close_session(session)


def test_a_live_robot_refuses_a_request_of_another_version(demo_fleet: LocalFleet) -> None:
    request = {"wire": OTHER, "id": "c1", "call": {"skill": "navigation", "argument": "kitchen"}}
    [(_, answer)] = asyncio.run(_execute(demo_fleet, json.dumps(request)))
    reply = ExecuteReply.model_validate_json(answer)
    assert reply.id == "c1" and reply.outcome.kind is OutcomeKind.REFUSED
    assert reply.outcome.reason == f"refused: the request cannot be read (Value error, {SAID})"
