"""Real fleets on loopback for the tests: a world and robot processes, killed by ``stop``."""

from __future__ import annotations

import asyncio
import contextlib
import os
import secrets
import signal
import socket
import subprocess
import sys
from dataclasses import dataclass, field
from pathlib import Path

from onsite.fleet.manage.launcher import Process as Started
from onsite.fleet.manage.launcher import wait_until_up
from onsite.fleet.security.owner import OWNER_ENV
from onsite.fleet.wire.protocol import world_key
from onsite.fleet.wire.session import Bridge, Endpoints, close_session, open_session
from onsite.knowledge import save_knowledge
from onsite.knowledge_sets import paper_tables

TIME_SCALE = 0.01
"""Wall seconds per simulated second: the demo's 66 s take under a second."""


def free_port() -> int:
    """A TCP port on 127.0.0.1 that nothing listens on (asked of the OS)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


@dataclass
class LocalFleet:
    """A fleet of processes started by a test; ``stop`` kills every one of them."""

    name: str
    endpoint: str
    logs: Path
    env: dict[str, str]
    procs: list[tuple[str, subprocess.Popen[bytes], Path]] = field(default_factory=list)

    def start(self, role: str, *args: str) -> subprocess.Popen[bytes]:
        """Start ``python -m onsite ARGS`` as ``role`` (a robot id or ``world``)."""
        log = self.logs / f"{role}-{len(self.procs)}.log"
        with log.open("wb") as out:
            proc = subprocess.Popen([sys.executable, "-m", "onsite", *args], stdout=out,
                                    stderr=subprocess.STDOUT, env=self.env)
        self.procs.append((role, proc, log))
        return proc

    def world(self) -> subprocess.Popen[bytes]:
        return self.start("world", "fleet", "world", "--fleet-name", self.name, "--listen", self.endpoint)

    def robot(self, robot: str, *extra: str) -> subprocess.Popen[bytes]:
        args = ["robot", "serve", "--robot", robot, "--fleet-name", self.name, "--connect", self.endpoint,
                "--time-scale", str(TIME_SCALE), *extra]
        if "--observations" not in extra and "--knowledge" not in extra:
            args += ["--knowledge", "paper_tables"]
        return self.start(robot, *args)

    def wait(self, robots: list[str], timeout: float = 60.0) -> None:
        """Wait until the world and ``robots`` are live (a process that died fails the test)."""
        started = [Started(role=r, pid=p.pid, argv=[], log=str(log))
                   for r, p, log in self.procs if p.poll() is None]
        asyncio.run(wait_until_up(self.endpoint, self.name, robots, started, timeout))

    def reset_world(self) -> None:
        """Put every object back in its room (the world process's ``reset`` query, as the owner)."""
        asyncio.run(_ask(self.endpoint, world_key(self.name, "reset"), self.env[OWNER_ENV]))

    def pid(self, role: str) -> int:
        """The PID of the last live process started as ``role``."""
        return [p for r, p, _ in self.procs if r == role and p.poll() is None][-1].pid

    def stop(self) -> None:
        """Kill every process this fleet started (continuing stopped ones first) and reap it."""
        for _, proc, _ in self.procs:
            if proc.poll() is None:
                with contextlib.suppress(ProcessLookupError):
                    os.kill(proc.pid, signal.SIGCONT)
                    proc.kill()
        for _, proc, _ in self.procs:
            with contextlib.suppress(subprocess.TimeoutExpired):
                proc.wait(timeout=10)


async def _ask(endpoint: str, key: str, payload: str | None = None) -> list[tuple[str, str]]:
    session = open_session(Endpoints(connect=(endpoint,)))
    try:
        return await Bridge(session, asyncio.get_running_loop()).get(key, payload=payload)
    finally:
        close_session(session)


def make_fleet(tmp: Path, name: str) -> LocalFleet:
    logs = tmp / "logs"
    logs.mkdir(parents=True, exist_ok=True)
    env = {**os.environ, "ONSITE_CACHE_DIR": str(tmp / "cache"), OWNER_ENV: secrets.token_hex(16)}
    return LocalFleet(name=name, endpoint=f"tcp/127.0.0.1:{free_port()}", logs=logs, env=env)


def own_knowledge(fleet: LocalFleet, robot: str) -> Path:
    """A knowledge file of ``robot`` alone (a real robot brings its own)."""
    folder = fleet.logs / f"{robot}-knowledge"
    return save_knowledge({robot: paper_tables()[robot]}, folder)[0]
