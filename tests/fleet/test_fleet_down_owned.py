"""`onsite fleet down` stops only what its own `fleet up` started: a stale state file whose PIDs
now name another fleet's processes leaves them running, and says so."""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest
from fleetproc import free_port

from onsite.fleet.manage.launcher import PROCESS_ENV, Process, alive, not_ours, start_time
from onsite.fleet.manage.state_file import FleetState


def onsite(env: dict[str, str], *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "onsite", *args], capture_output=True, text=True,
                          env=env, timeout=120)


def _state(cache: Path, fleet: str) -> FleetState:
    return FleetState.model_validate_json((cache / "fleet" / f"{fleet}.json").read_text())


@pytest.fixture
def env(tmp_path: Path) -> Iterator[dict[str, str]]:
    """A cache of its own; whatever a state file there still names is killed at the end."""
    env = {**os.environ, "ONSITE_CACHE_DIR": str(tmp_path / "cache")}
    yield env
    for f in (tmp_path / "cache" / "fleet").glob("*.json"):
        for p in FleetState.model_validate_json(f.read_text()).processes:
            if alive(p.pid) and not_ours(p, FleetState.model_validate_json(f.read_text()).token) is None:
                with contextlib.suppress(ProcessLookupError):
                    os.kill(p.pid, signal.SIGKILL)


def _up(env: dict[str, str], *fleets: str) -> list[FleetState]:
    """``fleet up`` of one robot for each of ``fleets``, all at once."""
    ups = [subprocess.Popen([sys.executable, "-m", "onsite", "fleet", "up", "--fleet-name", f,
                             "--robots", "robot1", "--endpoint", f"tcp/127.0.0.1:{free_port()}",
                             "--time-scale", "0.01", "--knowledge", "paper_tables"], env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True)
           for f in fleets]
    for up in ups:
        out = up.communicate(timeout=120)[0]
        assert up.returncode == 0, out
    return [_state(Path(env["ONSITE_CACHE_DIR"]), f) for f in fleets]


def test_down_of_a_stale_state_file_leaves_another_fleets_processes_alone(
        env: dict[str, str]) -> None:
    cache = Path(env["ONSITE_CACHE_DIR"])
    a, b = _up(env, "flta", "fltb")
    assert a.token and b.token and a.token != b.token
    assert all(p.started == start_time(p.pid) for p in b.processes)
    down = onsite(env, "fleet", "down", "--fleet-name", "flta")
    assert down.returncode == 0 and "left alone" not in down.stdout, down.stdout + down.stderr
    assert all(alive(p.pid) for p in b.processes)
    b_pids = {p.role: p.pid for p in b.processes}  # a stale file of A naming B's PIDs now
    stale = a.model_copy(update={"processes": [p.model_copy(update={"pid": b_pids[p.role]})
                                               for p in a.processes]})
    (cache / "fleet" / "flta.json").write_text(stale.model_dump_json())
    again = onsite(env, "fleet", "down", "--fleet-name", "flta")
    assert again.returncode == 0, again.stderr
    lines = again.stdout.strip().splitlines()
    assert lines[0] == "fleet flta down; stopped nothing (already ended)" and len(lines) == 2
    reasons = ("started at another time", "runs another command")  # two started in one tick
    assert all(any(f"pid {pid} ({role}): {why}" in lines[1] for why in reasons)  # share a time
               for role, pid in b_pids.items()), lines
    assert all(alive(p.pid) for p in b.processes)  # fleet B's world, robot and router run on
    assert not (cache / "fleet" / "flta.json").exists()
    down_b = onsite(env, "fleet", "down", "--fleet-name", "fltb")
    assert down_b.returncode == 0 and sorted(down_b.stdout.split("stopped ")[1].strip().split(", ")) \
        == sorted(b_pids), down_b.stdout
    assert not any(alive(p.pid) for p in b.processes)


@pytest.fixture
def sleeper() -> Iterator[subprocess.Popen[bytes]]:
    """A process with a token in its environment, as fleet up starts them."""
    argv = [sys.executable, "-c", "import time; time.sleep(60)"]
    proc = subprocess.Popen(argv, env={**os.environ, PROCESS_ENV: "t0k3n"})
    yield proc
    proc.kill()
    proc.wait()


def test_a_pid_is_ours_only_with_its_start_time_command_and_token(
        sleeper: subprocess.Popen[bytes]) -> None:
    argv = [sys.executable, "-c", "import time; time.sleep(60)"]
    started = start_time(sleeper.pid)
    me = Process(role="world", pid=sleeper.pid, argv=argv, log="x", started=started)
    assert started is not None and not_ours(me, "t0k3n") is None
    assert not_ours(me.model_copy(update={"started": started - 1}), "t0k3n") == (
        "started at another time (its PID was reused)")
    assert not_ours(me.model_copy(update={"argv": [*argv, "x"]}), "t0k3n") == "runs another command"
    assert not_ours(me, "another") == "not of this fleet's start (another token)"
    older = me.model_copy(update={"started": None})  # a state file written before start times
    assert not_ours(older, "") is None
    assert not_ours(older.model_copy(update={"argv": ["onsite"]}), "") == "runs another command"
