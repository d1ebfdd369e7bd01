"""``onsite fleet up|down``: the world and one process per robot on this machine, by their PIDs.

The state file (``<cache>/fleet/<name>.json``) keeps each process's PID, command and log file,
so ``down`` stops exactly the processes ``up`` started, never others by name.
"""

from __future__ import annotations

import asyncio
import contextlib
import os
import signal
import subprocess
import sys
import time
from pathlib import Path
from typing import Any

from pydantic import BaseModel

from onsite.cache_dirs import cache_dir
from onsite.errors import UsageError
from onsite.fleet.discovery import live_robots
from onsite.fleet.protocol import world_key
from onsite.fleet.session import Bridge, Endpoints, close_session, open_session_waiting


class Process(BaseModel):
    """One started process: its role (``world`` or a robot id), PID, command and log."""

    role: str
    pid: int
    argv: list[str]
    log: str


class FleetState(BaseModel):
    """What ``fleet up`` started, for ``fleet down`` and ``fleet status``."""

    fleet: str
    endpoint: str
    scenario: str
    processes: list[Process]


def state_path(fleet: str) -> Path:
    return cache_dir("fleet") / f"{fleet}.json"


def read_state(fleet: str) -> FleetState | None:
    path = state_path(fleet)
    return FleetState.model_validate_json(path.read_text()) if path.is_file() else None


def alive(pid: int) -> bool:
    """Whether ``pid`` runs (a zombie child counts as ended)."""
    with contextlib.suppress(ChildProcessError):
        if os.waitpid(pid, os.WNOHANG)[0] == pid:
            return False
    try:
        os.kill(pid, 0)
    except (ProcessLookupError, PermissionError):
        return False
    return True


def spawn(role: str, args: list[str], logs: Path) -> Process:
    """Start ``python -m onsite ARGS`` detached, its output in ``logs/<role>.log``."""
    argv = [sys.executable, "-m", "onsite", *args]
    log = logs / f"{role}.log"
    with log.open("wb") as out:
        proc = subprocess.Popen(argv, stdout=out, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                start_new_session=True)
    return Process(role=role, pid=proc.pid, argv=argv, log=str(log))


def robot_args(robot: str, scenario: str, fleet: str, endpoint: str, extra: list[str]) -> list[str]:
    return ["robot", "serve", "--robot", robot, "--scenario", scenario, "--fleet-name", fleet,
            "--connect", endpoint, *extra]


async def wait_until_up(endpoint: str, fleet: str, robots: list[str], procs: list[Process],
                   timeout: float) -> None:
    """Wait until the world and every robot are live; a process that died says why."""
    until = time.monotonic() + timeout
    session = await _connect(endpoint, procs, until)
    bridge = Bridge(session, asyncio.get_running_loop())
    try:
        while True:
            _check_alive(procs)
            world = await bridge.get(world_key(fleet, "alive"), liveliness=True, timeout=0.5)
            missing = sorted(set(robots) - set(await live_robots(bridge, fleet, timeout=0.5)))
            if world and not missing:
                return
            if time.monotonic() > until:
                where = Path(procs[0].log).parent
                raise UsageError(f"fleet {fleet} not up after {timeout:g} s (missing: "
                                 f"{', '.join(missing) or 'world'}); see the logs in {where}")
            await asyncio.sleep(0.2)
    finally:
        bridge.close()
        close_session(session)


async def _connect(endpoint: str, procs: list[Process], until: float) -> Any:
    """A session to the hub, retried while it starts (a process that died says why)."""
    while True:
        _check_alive(procs)
        try:
            return await open_session_waiting(Endpoints(connect=(endpoint,)), timeout=0.0)
        except UsageError:
            if time.monotonic() > until:
                raise
            await asyncio.sleep(0.2)


def _check_alive(procs: list[Process]) -> None:
    dead = [p for p in procs if not alive(p.pid)]
    if dead:
        raise UsageError(f"{dead[0].role} exited at start: {_tail(dead[0].log)}")


def _tail(log: str, lines: int = 3) -> str:
    text = Path(log).read_text(errors="replace").strip().splitlines()
    return " | ".join(text[-lines:]) or f"no output (log {log})"


def fleet_up(scenario: str, robots: list[str], fleet: str, endpoint: str, world_args: list[str],
             robot_extra: list[str], timeout: float = 60.0) -> FleetState:
    """Start the world (listening on ``endpoint``) and the robots; stop them all on failure."""
    old = read_state(fleet)
    if old is not None and any(alive(p.pid) for p in old.processes):
        raise UsageError(f"fleet {fleet} is already up (onsite fleet down --fleet-name {fleet} first)")
    logs = cache_dir("fleet") / fleet
    logs.mkdir(parents=True, exist_ok=True)
    procs = [spawn("world", ["fleet", "world", "--scenario", scenario, "--fleet-name", fleet,
                             "--listen", endpoint, *world_args], logs)]
    state = _save(FleetState(fleet=fleet, endpoint=endpoint, scenario=scenario, processes=procs))
    try:
        for r in robots:
            procs.append(spawn(r, robot_args(r, scenario, fleet, endpoint, robot_extra), logs))
            state = _save(state.model_copy(update={"processes": list(procs)}))
        asyncio.run(wait_until_up(endpoint, fleet, robots, procs, timeout))
    except BaseException:
        stop_processes(procs)
        state_path(fleet).unlink(missing_ok=True)
        raise
    return state


def _save(state: FleetState) -> FleetState:
    """Write the state file at once, so ``down`` can stop whatever was already started."""
    state_path(state.fleet).write_text(state.model_dump_json(indent=2))
    return state


def stop_processes(procs: list[Process], grace: float = 5.0) -> list[str]:
    """SIGTERM each live process (robots first), SIGKILL what is left after ``grace``."""
    ordered = sorted(procs, key=lambda p: p.role == "world")
    live = [p for p in ordered if alive(p.pid) and _ours(p)]
    for p in live:
        with contextlib.suppress(ProcessLookupError):
            os.kill(p.pid, signal.SIGTERM)
    until = time.monotonic() + grace
    while any(alive(p.pid) for p in live) and time.monotonic() < until:
        time.sleep(0.05)
    for p in live:
        if alive(p.pid):
            with contextlib.suppress(ProcessLookupError):
                os.kill(p.pid, signal.SIGKILL)
    return [p.role for p in live]


def _ours(p: Process) -> bool:
    """The PID still runs the command we started (not a reused PID); assumed where /proc is absent."""
    cmdline = Path(f"/proc/{p.pid}/cmdline")
    try:
        return "onsite" in cmdline.read_bytes().decode(errors="replace")
    except OSError:
        return not cmdline.parent.parent.is_dir()


def fleet_down(fleet: str) -> list[str]:
    """Stop what ``fleet up`` started for ``fleet``; returns the roles stopped."""
    state = read_state(fleet)
    if state is None:
        raise UsageError(f"fleet {fleet} is not up on this machine (no state file {state_path(fleet)})")
    stopped = stop_processes(state.processes)
    state_path(fleet).unlink(missing_ok=True)
    return stopped
