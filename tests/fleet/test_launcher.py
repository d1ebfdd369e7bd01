"""`onsite fleet up|down` on this machine: processes started and stopped by their PIDs."""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from fleetproc import free_port

from onsite.errors import UsageError
from onsite.fleet.manage.launcher import FleetState, alive, fleet_down, fleet_up


def onsite(env: dict[str, str], *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "onsite", *args], capture_output=True, text=True,
                          env=env, timeout=120)


def test_fleet_up_then_down_stops_every_process_it_started(tmp_path: Path,
                                                           monkeypatch: pytest.MonkeyPatch) -> None:
    env = {**os.environ, "ONSITE_CACHE_DIR": str(tmp_path / "cache")}
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    state_file = tmp_path / "cache" / "fleet" / "updown.json"
    try:
        up = onsite(env, "fleet", "up", "--fleet-name", "updown", "--endpoint", endpoint,
                    "--time-scale", "0.01", "--knowledge", "paper_tables")
        assert up.returncode == 0, up.stderr + up.stdout
        state = FleetState.model_validate_json(state_file.read_text())
        assert sorted(p.role for p in state.processes) == ["robot1", "robot2", "router", "world"]
        assert state.links == "direct"  # a small plain fleet on loopback: linked to each other
        linked = [p.argv[p.argv.index("--links") + 1] for p in state.processes if "--links" in p.argv]
        assert linked == ["direct"] * 3  # the world and both robots; the router is the hub
        monkeypatch.setenv("ONSITE_CACHE_DIR", env["ONSITE_CACHE_DIR"])
        with pytest.raises(UsageError, match="already up"):
            fleet_up("paper_house", ["robot1"], "updown", endpoint, [], [])
        down = onsite(env, "fleet", "down", "--fleet-name", "updown")
        assert down.returncode == 0 and "robot1" in down.stdout
        assert not any(alive(p.pid) for p in state.processes) and not state_file.exists()
        with pytest.raises(UsageError, match="not up"):
            fleet_down("updown")  # nothing left to stop
    finally:
        if state_file.exists():
            for p in FleetState.model_validate_json(state_file.read_text()).processes:
                with contextlib.suppress(ProcessLookupError):
                    os.kill(p.pid, signal.SIGKILL)


def test_a_robot_command_with_a_bad_option_fails_in_one_line(tmp_path: Path) -> None:
    env = {**os.environ, "ONSITE_CACHE_DIR": str(tmp_path / "cache")}
    out = onsite(env, "robot", "serve", "--robot", "robot9", "--connect", f"tcp/127.0.0.1:{free_port()}")
    assert out.returncode == 2 and "unknown robot 'robot9'" in out.stderr and "Traceback" not in out.stderr
    out = onsite(env, "robot", "serve", "--robot", "robot1", "--connect", "localhost")
    assert out.returncode == 2 and "PROTOCOL/HOST:PORT" in out.stderr
    out = onsite(env, "robot", "serve", "--robot", "robot1", "--links", "sideways")
    assert out.returncode == 2 and "--links: use hub or direct" in out.stderr
    out = onsite(env, "fleet", "up", "--secure", "--links", "direct", "--fleet-name", "x")
    assert out.returncode == 2 and "secure fleet links through its router" in out.stderr
    assert "Traceback" not in out.stderr and not (tmp_path / "cache" / "fleet" / "x").exists()
