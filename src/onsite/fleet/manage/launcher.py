"""``onsite fleet up|down``: the router(s), the world and one process per robot, by their PIDs.

The router is its own process (``onsite fleet router``), started first: the world and the robots
connect to it as clients, so the world can die without cutting the robots off. The state file
(``<cache>/fleet/<name>.json``, see ``state_file``) keeps each process's PID, start time,
command and log, and the start's token every process has in its environment, so ``down`` stops
exactly the processes ``up`` started: a PID that now names another process (another fleet's, a
reused one) is left alone and said.
"""

from __future__ import annotations

import asyncio
import contextlib
import os
import secrets
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from onsite.cache_dirs import cache_dir
from onsite.errors import UsageError
from onsite.files import open_output
from onsite.fleet.manage.state_file import (
    FleetState,
    Process,
    StateFileError,
    load_state,
    read_state,
    remove_state,
    save_state,
    state_path,
)
from onsite.fleet.security.owner import new_owner_token, remove_owner_token
from onsite.fleet.security.secure import config_path, robot_config
from onsite.fleet.wire.session import DIRECT_MAX_ROBOTS, Links, on_loopback, split_endpoints

__all__ = ["Down", "FleetState", "Process", "alive", "fleet_down", "fleet_folder", "fleet_up",
           "not_ours", "start_timeout", "stop_fleet", "stop_processes", "wait_until_up"]

START_BASE, START_PER_ROBOT = 60.0, 1.0
"""``fleet up``'s default start timeout: a base plus a share per robot (96 robots: 156 s)."""
POLL = 0.02
PROCESS_ENV = "ONSITE_FLEET_PROCESS"
"""Every process ``fleet up`` starts has this start's token in its environment."""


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


def start_time(pid: int) -> int | None:
    """When ``pid`` started (clock ticks after boot, ``/proc/PID/stat`` field 22); None when
    unknown (no such process, no ``/proc``)."""
    try:
        return int(Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[19])
    except (OSError, IndexError, ValueError):
        return None


def spawn(role: str, args: list[str], logs: Path, token: str = "") -> Process:
    """Start ``python -m onsite ARGS`` detached, its output in ``logs/<role>.log``, with the
    start's ``token`` in its environment."""
    argv = [sys.executable, "-m", "onsite", *args]
    log = logs / f"{role}.log"
    env = {**os.environ, PROCESS_ENV: token} if token else None
    with open_output(log, "process log") as out:
        proc = subprocess.Popen(argv, stdout=out, stderr=subprocess.STDOUT, stdin=subprocess.DEVNULL,
                                start_new_session=True, env=env)
    return Process(role=role, pid=proc.pid, argv=argv, log=str(log), started=start_time(proc.pid))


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
    from onsite.fleet.wire.discovery import live_robots
    from onsite.fleet.wire.protocol import world_key
    from onsite.fleet.wire.session import Bridge, close_session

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
                                 "a large fleet may need a longer start timeout",
                                 param="start_timeout")
            await asyncio.sleep(0.2)
    finally:
        bridge.close()
        close_session(session)


async def _connect(endpoint: str, procs: list[Process], until: float,
                   config: Path | None = None) -> Any:
    """A session to the hub (with ``config``: as a secure fleet's coordinator), retried while it
    starts (a process that died says why)."""
    from onsite.fleet.wire.session import Endpoints, open_session_waiting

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
    from onsite.fleet.wire.session import close_session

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
                         "every message: link it through the router (hub) instead", param="links")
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
    if old is not None and any(alive(p.pid) and not_ours(p, old.token) is None for p in old.processes):
        raise UsageError(f"fleet {fleet} is already up: take it down first (onsite fleet down)",
                         param="fleet_name")
    timeout = start_timeout(len(robots)) if timeout is None else timeout
    until = time.monotonic() + timeout
    logs = fleet_folder(fleet)
    logs.mkdir(parents=True, exist_ok=True)
    routers = [e for e in endpoint.split(",") if e]
    new_owner_token(fleet)  # the world reads it: only this machine's user may reset it
    token = secrets.token_hex(16)
    procs = [spawn("router" if i == 0 else f"router{i + 1}", router_args(routers, i, keys), logs, token)
             for i in range(len(routers))]
    state = save_state(FleetState(fleet=fleet, endpoint=endpoint, scenario=scenario, processes=procs,
                                  keys=str(keys or ""), links=links, token=token))
    linked = ["--links", links] if links != "hub" else []
    coordinator = coordinator_config(keys)
    try:
        asyncio.run(_wait_for_routers(routers, procs, until, coordinator))
        world = _reach(endpoint, None if keys is None else config_path(keys, "world"))
        procs.append(spawn("world", ["fleet", "world", "--scenario", scenario, "--fleet-name", fleet,
                                     *world, *linked, *world_args], logs, token))
        for r in robots:
            extra = [*robot_extra, *linked, *(own_args or {}).get(r, [])]
            procs.append(spawn(r, robot_args(r, scenario, fleet, endpoint, extra, keys), logs, token))
        state = save_state(state.model_copy(update={"processes": list(procs)}))
        asyncio.run(wait_until_up(endpoint, fleet, robots, procs, max(until - time.monotonic(), 0.0),
                                  coordinator))
    except BaseException:
        stop_processes(procs, token)
        remove_state(fleet)
        raise
    return state


def _stage(p: Process) -> int:
    """Stop order: the robots and the world, then the routers (so nobody loses its hub early)."""
    return 1 if p.role.startswith("router") else 0


@dataclass
class Down:
    """What ``fleet down`` did: the roles it stopped, and the PIDs it left alone with why."""

    stopped: list[str] = field(default_factory=list)
    spared: list[tuple[Process, str]] = field(default_factory=list)

    def spared_line(self) -> str:
        """One line naming every PID left alone and why ("" when none was)."""
        if not self.spared:
            return ""
        each = "; ".join(f"pid {p.pid} ({p.role}): {why}" for p, why in self.spared)
        return f"left alone {each}: not the processes fleet up started"


def stop_processes(procs: list[Process], token: str = "", grace: float = 5.0) -> Down:
    """SIGTERM the live processes that are still the ones started (``not_ours``) stage by
    stage, SIGKILL what is left after ``grace``; the others are left alone."""
    down = Down()
    live = []
    for p in (p for p in procs if alive(p.pid)):
        why = not_ours(p, token)
        if why is None:
            live.append(p)
        else:
            down.spared.append((p, why))
    live.sort(key=_stage)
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
    down.stopped = [p.role for p in live]
    return down


def not_ours(p: Process, token: str = "") -> str | None:
    """Why PID ``p.pid`` is not the process that was started as ``p`` (None: it is): another
    start time (a reused PID), another command, or no ``token`` in its environment (another
    fleet's, another start's). Where there is no ``/proc``, the PID is trusted."""
    proc = Path(f"/proc/{p.pid}")
    if not proc.parent.joinpath("self").is_dir():
        return None
    if p.started is not None and start_time(p.pid) != p.started:
        return "started at another time (its PID was reused)"
    try:
        argv = proc.joinpath("cmdline").read_bytes().split(b"\0")[:-1]
        env = proc.joinpath("environ").read_bytes().split(b"\0") if token else []
    except PermissionError:
        return "another user's process"
    except OSError:
        return "ended"
    if p.argv and argv != [a.encode() for a in p.argv]:
        return "runs another command"
    if token and f"{PROCESS_ENV}={token}".encode() not in env:
        return "not of this fleet's start (another token)"
    return None


def stop_fleet(fleet: str) -> Down:
    """Stop what ``fleet up`` started for ``fleet`` and remove its state file; PIDs that no longer
    name its processes are left alone (``Down.spared``)."""
    try:
        state = load_state(fleet)
    except StateFileError as err:
        remove_state(fleet)
        raise UsageError(f"{err}: removed it; stop the processes it named by hand") from err
    if state is None:
        raise UsageError(f"fleet {fleet} is not up on this machine (no state file {state_path(fleet)})")
    down = stop_processes(state.processes, state.token)
    remove_state(fleet)
    remove_owner_token(fleet)
    return down


def fleet_down(fleet: str) -> list[str]:
    """Stop what ``fleet up`` started for ``fleet``; returns the roles stopped."""
    return stop_fleet(fleet).stopped
