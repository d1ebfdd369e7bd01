"""A fleet started by ``fleet up`` knows its robots: any other live robot (a fake one announced
by a process on the network, or one started by hand) is left out of a run, as an alarm."""

from __future__ import annotations

import logging
from pathlib import Path

import pytest

from onsite.cli.fleet import FleetChoice
from onsite.errors import UsageError
from onsite.fleet.manage.state_file import FleetState, Process, save_state
from onsite.fleet.run.coordinator import Fleet, only_members


def _started(fleet: str, roles: list[str]) -> None:
    save_state(FleetState(fleet=fleet, endpoint="tcp/127.0.0.1:7447", scenario="paper_house",
                          processes=[Process(role=r, pid=1, argv=[], log="") for r in roles]))


def test_a_robot_fleet_up_did_not_start_is_left_out_as_an_alarm(
        caplog: pytest.LogCaptureFixture) -> None:
    options = Fleet(name="lab", members=["robot1", "robot2"])
    with caplog.at_level(logging.WARNING):
        assert only_members(["robot1", "robot2", "robot7"], options) == ["robot1", "robot2"]
    [line] = [r.getMessage() for r in caplog.records]
    assert line.startswith("ALARM: robot(s) robot7 live on fleet lab are not among")
    assert only_members(["robot7"], Fleet()) == ["robot7"]  # members unknown: all
    with pytest.raises(UsageError, match="none of fleet lab's robots"):
        only_members(["robot7"], options)


def test_the_members_come_from_this_machines_state_file(tmp_path: Path,
                                                       monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("ONSITE_CACHE_DIR", str(tmp_path))
    _started("lab", ["router", "router2", "world", "robot1", "robot2"])
    assert FleetChoice(fleet=True, fleet_name="lab").provider().members == ["robot1", "robot2"]
    given = FleetChoice(fleet=True, fleet_name="lab", wait_robots="robot1,robot7")
    assert given.provider().members is None  # the robots named are the ones to use
    elsewhere = FleetChoice(fleet=True, fleet_name="lab", connect=["tcp/10.0.0.2:7447"])
    assert elsewhere.provider().members is None  # another machine's fleet: its robots unknown
    assert FleetChoice(fleet=True, fleet_name="other").provider().members is None
