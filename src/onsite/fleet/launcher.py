"""``onsite fleet up|down``: the router(s), the world and one process per robot, by their PIDs.

The router is its own process (``onsite fleet router``), started first: the world and the robots
connect to it as clients, so the world can die without cutting the robots off. The state file
(``<cache>/fleet/<name>.json``, see ``state_file``) keeps each process's PID, command and log,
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

from onsite.cache_dirs import cache_dir
from onsite.errors import UsageError
from onsite.fleet.owner import new_owner_token, remove_owner_token
from onsite.fleet.secure import config_path, robot_config
from onsite.fleet.session import DIRECT_MAX_ROBOTS, Links, on_loopback, split_endpoints
from onsite.fleet.state_file import (
    FleetState,
    Process,
    StateFileError,
    load_state,
    read_state,
    remove_state,
    save_state,
    state_path,
)

__all__ = ["FleetState", "Process", "alive", "fleet_down", "fleet_folder", "fleet_up", "start_timeout",
           "stop_processes", "wait_until_up"]

START_BASE, START_PER_ROBOT = 60.0, 1.0
"""``fleet up``'s default start timeout: a base plus a share per robot (96 robots: 156 s)."""
POLL = 0.02


def start_timeout(robots: int) -> float:
    """Seconds ``fleet up`` waits for ``robots`` robots by default (the start scales with them)."""
    return START_BASE + START_PER_ROBOT * robots


def alive(pid: int) -> bool:
    """Whether ``pid`` runs: a child that exited is reaped, a zombie of another parent counts as ended."""
    with contextlib.suppress(ChildProcessError):
        if os.waitpid(pid, os.WNOHANG)[0] == pid:
            return False
    try:
        fields = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()
        return fields[0] not in ("Z", "X")
    except (OSError, IndexError):
        pass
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


def _reach(endpoint: str, config: Path | None) -> list[str]:
    """How a client reaches the fleet: its secure config (which names the routers), or the endpoint."""
    return ["--zenoh-config", str(config)] if config is not None else ["--connect", endpoint]


def robot_args(robot: str, scenario: str, fleet: str, endpoint: str, extra: list[str],
               keys: Path | None = None) -> list[str]:
    config = robot_config(keys, robot) if keys is not None else None
    return ["robot", "serve", "--robot", robot, "--scenario", scenario, "--fleet-name", fleet,
            *_reach(endpoint, config), *extra]


def router_args(endpoints: list[str], i: int, keys: Path | None = None) -> list[str]:
    """Router ``i`` listens on its endpoint and connects to the routers started before it (a mesh);
    a secure fleet's router uses its config (mutual TLS, the ACL)."""
    peers = [a for e in endpoints[:i] for a in ("--connect", e)]
    secure = ["--zenoh-config", str(config_path(keys, "router"))] if keys is not None else []
    return ["fleet", "router", "--listen", endpoints[i], *peers, *secure]


def coordinator_config(keys: Path | None) -> Path | None:
    """The coordinator's Zenoh config of a secure fleet's keys folder (None: not secure)."""
    return None if keys is None else config_path(keys, "coordinator")


async def wait_until_up(endpoint: str, fleet: str, robots: list[str], procs: list[Process],
                        timeout: float, config: Path | None = None) -> None:
    """Wait until the world and every robot are live; a process that died says why."""
    from onsite.fleet.discovery import live_robots
    from onsite.fleet.protocol import world_key
    from onsite.fleet.session import Bridge, close_session

    until = time.monotonic() + timeout
    session = await _connect(endpoint, procs, until, config)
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
                                 f"{', '.join(missing) or 'world'}); see the logs in {where}; "
                                 "a large fleet may need a longer --start-timeout")
            await asyncio.sleep(0.2)
    finally:
        bridge.close()
        close_session(session)


async def _connect(endpoint: str, procs: list[Process], until: float,
                   config: Path | None = None) -> Any:
    """A session to the hub (with ``config``: as a secure fleet's coordinator), retried while it
    starts (a process that died says why)."""
    from onsite.fleet.session import Endpoints, open_session_waiting

    where = Endpoints(connect=split_endpoints([endpoint]), config_file=config)
    while True:
        _check_alive(procs)
        try:
            return await open_session_waiting(where, timeout=0.0)
        except UsageError:
            if time.monotonic() > until:
                raise
            await asyncio.sleep(0.2)


async def _wait_for_routers(endpoints: list[str], procs: list[Process], until: float,
                            config: Path | None = None) -> None:
    """Every router accepts a session (so the world, which does not retry, finds one)."""
    from onsite.fleet.session import close_session

    for e in endpoints:
        close_session(await _connect(e, procs, until, config))


def _check_alive(procs: list[Process]) -> None:
    dead = [p for p in procs if not alive(p.pid)]
    if dead:
        raise UsageError(f"{dead[0].role} exited at start: {_tail(dead[0].log)}")


def _tail(log: str, lines: int = 3) -> str:
    text = Path(log).read_text(errors="replace").strip().splitlines()
    return " | ".join(text[-lines:]) or f"no output (log {log})"


def fleet_folder(fleet: str) -> Path:
    """The fleet's own folder (its processes' logs, each robot's knowledge file)."""
    return cache_dir("fleet") / fleet


def fleet_links(choice: str, endpoint: str, secure: bool, robots: int) -> Links:
    """``--links auto``: direct for a plain fleet on this machine's loopback of at most
    ``DIRECT_MAX_ROBOTS`` robots (every process reaches every other, the clique stays small);
    else through the router. A secure fleet always goes through its router (its ACL)."""
    if choice not in ("auto", "hub", "direct"):
        raise UsageError("use auto, hub or direct", param="links")
    if choice == "direct" and secure:
        raise UsageError("a secure fleet links through its router, whose access control must see "
                         "every message: drop --links direct", param="links")
    if choice in ("hub", "direct"):
        return "direct" if choice == "direct" else "hub"
    small = robots <= DIRECT_MAX_ROBOTS
    return "direct" if small and not secure and on_loopback(split_endpoints([endpoint])) else "hub"


def fleet_up(scenario: str, robots: list[str], fleet: str, endpoint: str, world_args: list[str],
             robot_extra: list[str], timeout: float | None = None,
             keys: Path | None = None, own_args: dict[str, list[str]] | None = None,
             links: Links = "hub") -> FleetState:
    """Start the router(s) on ``endpoint`` (``E1,E2``: one each, meshed), the world and the robots
    (each given ``robot_extra`` and its ``own_args``, e.g. its own knowledge file), linked
    through the routers or directly (``links``).

    With ``keys`` (a folder ``secure.make_fleet_keys`` wrote for these robots and endpoints), a
    secure fleet: mutual TLS and the router's ACL. Waits ``timeout`` seconds (default
    ``start_timeout(len(robots))``); stops them all on failure.
    """
    old = read_state(fleet)
    if old is not None and any(alive(p.pid) for p in old.processes):
        raise UsageError(f"fleet {fleet} is already up (onsite fleet down --fleet-name {fleet} first)")
    timeout = start_timeout(len(robots)) if timeout is None else timeout
    until = time.monotonic() + timeout
    logs = fleet_folder(fleet)
    logs.mkdir(parents=True, exist_ok=True)
    routers = [e for e in endpoint.split(",") if e]
    new_owner_token(fleet)  # the world reads it: only this machine's user may reset it
    procs = [spawn("router" if i == 0 else f"router{i + 1}", router_args(routers, i, keys), logs)
             for i in range(len(routers))]
    state = save_state(FleetState(fleet=fleet, endpoint=endpoint, scenario=scenario, processes=procs,
                                  keys=str(keys or ""), links=links))
    linked = ["--links", links] if links != "hub" else []
    coordinator = coordinator_config(keys)
    try:
        asyncio.run(_wait_for_routers(routers, procs, until, coordinator))
        world = _reach(endpoint, None if keys is None else config_path(keys, "world"))
        procs.append(spawn("world", ["fleet", "world", "--scenario", scenario, "--fleet-name", fleet,
                                     *world, *linked, *world_args], logs))
        for r in robots:
            extra = [*robot_extra, *linked, *(own_args or {}).get(r, [])]
            procs.append(spawn(r, robot_args(r, scenario, fleet, endpoint, extra, keys), logs))
        state = save_state(state.model_copy(update={"processes": list(procs)}))
        asyncio.run(wait_until_up(endpoint, fleet, robots, procs, max(until - time.monotonic(), 0.0),
                                  coordinator))
    except BaseException:
        stop_processes(procs)
        remove_state(fleet)
        raise
    return state


def _stage(p: Process) -> int:
    """Stop order: the robots and the world, then the routers (so nobody loses its hub early)."""
    return 1 if p.role.startswith("router") else 0


def stop_processes(procs: list[Process], grace: float = 5.0) -> list[str]:
    """SIGTERM the live processes stage by stage, SIGKILL what is left after ``grace``."""
    live = sorted((p for p in procs if alive(p.pid) and _ours(p)), key=_stage)
    until = time.monotonic() + grace
    for stage in sorted({_stage(p) for p in live}):
        group = [p for p in live if _stage(p) == stage]
        for p in group:
            with contextlib.suppress(ProcessLookupError):
                os.kill(p.pid, signal.SIGTERM)
        while any(alive(p.pid) for p in group) and time.monotonic() < until:
            time.sleep(POLL)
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
    try:
        state = load_state(fleet)
    except StateFileError as err:
        remove_state(fleet)
        raise UsageError(f"{err}: removed it; stop the processes it named by hand") from err
    if state is None:
        raise UsageError(f"fleet {fleet} is not up on this machine (no state file {state_path(fleet)})")
    stopped = stop_processes(state.processes)
    remove_state(fleet)
    remove_owner_token(fleet)
    return stopped
