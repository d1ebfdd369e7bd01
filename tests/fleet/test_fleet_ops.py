"""Managing a fleet: its state file, reaping, status on its own endpoint, reset, user configs."""

from __future__ import annotations

import json
import logging
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest
from fleetproc import free_port

from onsite.errors import UsageError
from onsite.fleet.manage.launcher import alive, fleet_down, start_timeout
from onsite.fleet.manage.state_file import FleetState, Process, read_state, save_state, state_path
from onsite.fleet.wire.session import Endpoints, split_endpoints, zenoh_config


def onsite(env: dict[str, str], *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "onsite", *args], capture_output=True, text=True,
                          env=env, timeout=180)


@pytest.fixture
def cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> dict[str, str]:
    monkeypatch.setenv("ONSITE_CACHE_DIR", str(tmp_path / "cache"))
    return {**os.environ, "ONSITE_CACHE_DIR": str(tmp_path / "cache")}


def test_endpoints_are_given_repeated_or_comma_separated() -> None:
    assert split_endpoints(["tcp/127.0.0.1:1, tcp/127.0.0.1:2", "tcp/127.0.0.1:1"]) == (
        "tcp/127.0.0.1:1", "tcp/127.0.0.1:2")
    with pytest.raises(UsageError, match="PROTOCOL/HOST:PORT"):
        split_endpoints(["tcp/127.0.0.1:1,localhost"])


def test_onsites_lease_and_no_multicast_apply_on_top_of_a_users_file(
        tmp_path: Path, caplog: pytest.LogCaptureFixture) -> None:
    mine = tmp_path / "mine.json5"
    mine.write_text('{mode: "client", transport: {link: {tx: {lease: 10000}}}}')
    theirs = tmp_path / "theirs.json5"
    theirs.write_text('{mode: "client", transport: {link: {tx: {lease: 30000}}}, '
                      'scouting: {multicast: {enabled: true}}}')
    with caplog.at_level(logging.WARNING):
        quiet = zenoh_config(Endpoints(config_file=mine))
        assert not caplog.records  # Zenoh's own default is not the user's choice
        loud = zenoh_config(Endpoints(config_file=theirs))
    for conf in (quiet, loud):
        assert json.loads(conf.get_json("transport/link/tx/lease")) == 2000
        assert json.loads(conf.get_json("scouting/multicast/enabled")) is False
        assert json.loads(conf.get_json("mode")) == "client"
    assert len(caplog.records) == 1
    assert "lease 30000 -> 2000" in caplog.text and "multicast/enabled true -> false" in caplog.text


def test_the_start_timeout_scales_with_the_fleet() -> None:
    assert start_timeout(2) < start_timeout(96) and start_timeout(96) >= 150


def test_a_state_file_is_written_whole_and_a_corrupt_one_is_reported_and_replaced(
        cache: dict[str, str], caplog: pytest.LogCaptureFixture) -> None:
    state = FleetState(fleet="ops", endpoint="tcp/127.0.0.1:1", scenario="paper_house",
                       processes=[Process(role="world", pid=1, argv=[], log="x")])
    save_state(state)
    assert read_state("ops") == state and os.listdir(state_path("ops").parent) == ["ops.json"]
    state_path("ops").write_text('{"fleet": "ops", "endp')
    with caplog.at_level(logging.WARNING):
        assert read_state("ops") is None
    assert len(caplog.records) == 1 and "unreadable" in caplog.text
    down = onsite(cache, "fleet", "down", "--fleet-name", "ops")
    assert down.returncode == 2 and "Traceback" not in down.stderr
    assert len(down.stderr.strip().splitlines()) == 1 and "unreadable" in down.stderr
    assert not state_path("ops").exists()


def test_status_and_run_use_the_fleets_own_endpoint_unless_told(cache: dict[str, str]) -> None:
    from onsite.cli.fleet import FleetChoice
    from onsite.fleet.manage.local import local_endpoints

    save_state(FleetState(fleet="mine", endpoint="tcp/127.0.0.1:1,tcp/127.0.0.1:2",
                          scenario="paper_house", processes=[]))
    assert local_endpoints("mine")[0].connect == ("tcp/127.0.0.1:1", "tcp/127.0.0.1:2")
    assert local_endpoints("mine", ["tcp/127.0.0.1:3"])[0].connect == ("tcp/127.0.0.1:3",)
    assert local_endpoints("other")[0].connect == ("tcp/127.0.0.1:7447",)  # the default
    where = FleetChoice(fleet=True, fleet_name="mine").provider().endpoints
    assert where.connect == ("tcp/127.0.0.1:1", "tcp/127.0.0.1:2")


def _exited(pid: int, timeout: float = 30.0) -> None:
    """Wait (polling, not a fixed sleep) until ``pid`` has exited: a zombie, or gone."""
    until = time.monotonic() + timeout
    stat = Path(f"/proc/{pid}/stat")
    while stat.exists() and stat.read_text().rsplit(")", 1)[1].split()[0] != "Z":
        assert time.monotonic() < until, f"process {pid} did not exit"
        time.sleep(0.02)


def test_an_exited_process_is_not_alive_even_before_its_parent_reaps_it() -> None:
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    _exited(child.pid)
    assert not alive(child.pid)  # our own child: reaped
    orphan = subprocess.Popen(["sh", "-c", "sleep 0 & echo $!; exec sleep 30"], stdout=subprocess.PIPE,
                              text=True)
    try:
        assert orphan.stdout is not None
        zombie = int(orphan.stdout.readline())
        _exited(zombie)  # it has exited; its parent (now sleep) never reaps it
        assert Path(f"/proc/{zombie}/stat").read_text().rsplit(")", 1)[1].split()[0] == "Z"
        assert not alive(zombie) and alive(orphan.pid)
    finally:
        orphan.kill()
        orphan.wait()


def test_fleet_up_on_two_routers_then_status_reset_and_a_quick_down(cache: dict[str, str]) -> None:
    endpoint = f"tcp/127.0.0.1:{free_port()},tcp/127.0.0.1:{free_port()}"
    try:
        up = onsite(cache, "fleet", "up", "--fleet-name", "ops", "--endpoint", endpoint,
                    "--time-scale", "0.01", "--knowledge", "paper_tables", "--start-timeout", "150")
        assert up.returncode == 0, up.stderr + up.stdout
        roles = sorted(p.role for p in FleetState.model_validate_json(
            state_path("ops").read_text()).processes)
        assert roles == ["robot1", "robot2", "router", "router2", "world"]
        status = onsite(cache, "fleet", "status", "--fleet-name", "ops", "--json")  # no --connect
        assert status.returncode == 0, status.stderr
        rows = json.loads(status.stdout)
        assert [r["robot"] for r in rows] == ["robot1", "robot2"]
        assert all(r["step"] == "idle" and {"incarnation", "room", "holding"} <= set(r) for r in rows)
        table = onsite(cache, "fleet", "status", "--fleet-name", "ops")
        assert table.returncode == 0 and "2 live robot(s), linked directly" in table.stdout, table.stderr
        reset = onsite(cache, "fleet", "reset", "--fleet-name", "ops")
        assert reset.returncode == 0 and "world reset" in reset.stdout, reset.stderr
        began = time.monotonic()
        stopped = fleet_down("ops")
        took = time.monotonic() - began
        print(f"fleet down: {took:.2f} s")
        assert sorted(stopped) == roles and took < 3.0
    finally:
        if state_path("ops").exists():
            fleet_down("ops")


def test_reset_without_a_world_says_so_in_one_line(cache: dict[str, str]) -> None:
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    router = subprocess.Popen([sys.executable, "-m", "onsite", "fleet", "router", "--listen", endpoint],
                              env=cache, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    try:
        from routed import wait_session

        wait_session(endpoint)
        out = onsite(cache, "fleet", "reset", "--fleet-name", "real", "--connect", endpoint)
        assert out.returncode == 2 and "no simulated world answers on fleet real" in out.stderr
        assert "Traceback" not in out.stderr
    finally:
        router.kill()
        router.wait()


def test_status_rows_show_what_a_robot_says_and_a_dash_for_the_rest() -> None:
    from onsite.fleet.wire.discovery import _status_fields
    from onsite.fleet.wire.protocol import RobotStatus

    assert _status_fields(None) == {"incarnation": "-", "room": "-", "holding": "-"}
    assert _status_fields(RobotStatus(robot="robot1")) == {"incarnation": "-", "room": "-", "holding": "-"}
    said = _status_fields(RobotStatus(robot="robot1", incarnation="9f3a", room="kitchen",
                                      holding=["apple", "cup"]))
    assert said == {"incarnation": "9f3a", "room": "kitchen", "holding": "apple, cup"}
