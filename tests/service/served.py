"""A real `onsite serve` for the tests: its own process, port, data folder, cache and simulated
fleet on 127.0.0.1; every process it started is stopped however the test ends."""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import sys
import time
import urllib.request
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from onsite.errors import OnsiteError
from onsite.service.client import Client

ENDED = ("succeeded", "partly", "failed", "cancelled", "refused")
APPLE, BANANA = "Could you please find an apple?", "Could you please find a banana?"


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def wait_for(what: str, check: Callable[[], Any], timeout: float = 60.0, every: float = 0.02) -> Any:
    """``check()``'s first true answer, polled until ``timeout`` (then the test fails)."""
    until = time.monotonic() + timeout
    while True:
        answer = check()
        if answer:
            return answer
        if time.monotonic() > until:
            raise AssertionError(f"waited {timeout} s for {what}")
        time.sleep(every)


@dataclass
class Served:
    """One service and its fleet (named ``name``), started by ``start``, stopped by ``stop``."""

    root: Path
    name: str
    time_scale: float
    extra: tuple[str, ...] = ()
    port: int = field(default_factory=free_port)
    proc: subprocess.Popen[bytes] | None = None
    starts: int = 0

    @property
    def env(self) -> dict[str, str]:
        return {**os.environ, "ONSITE_CACHE_DIR": str(self.root / "cache"), "ONSITE_EMBEDDED": "off"}

    @property
    def data(self) -> Path:
        return self.root / "data"

    def start(self) -> Served:
        self.starts += 1
        log = (self.root / f"serve-{self.starts}.log").open("wb")
        self.proc = subprocess.Popen(
            [sys.executable, "-m", "onsite", "serve", "--planner", "grounded", "--model", "scripted",
             "--knowledge", "paper_tables", "--time-scale", str(self.time_scale), "--port",
             str(self.port), "--data", str(self.data), "--fleet-name", self.name, *self.extra],
            stdout=log, stderr=subprocess.STDOUT, env=self.env)
        wait_for("the service to answer", self._healthy, 120.0, 0.1)
        return self

    def _healthy(self) -> bool:
        assert self.proc is not None
        if self.proc.poll() is not None:
            raise AssertionError(f"onsite serve exited {self.proc.returncode}: {self.log()}")
        try:
            self.anonymous().call("GET", "/v1/health")
        except OnsiteError:
            return False
        return True

    def log(self) -> str:
        return (self.root / f"serve-{self.starts}.log").read_text(errors="replace")[-3000:]

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.port}"

    @property
    def token(self) -> str:
        return (self.data / "token").read_text().strip()

    def client(self) -> Client:
        return Client(self.url, self.token)

    def anonymous(self, token: str = "") -> Client:
        return Client(self.url, token)

    def submit(self, instruction: str, **more: Any) -> int:
        return int(self.client().call("POST", "/v1/tasks", {"instruction": instruction, **more})["id"])

    def task(self, task_id: int) -> dict[str, Any]:
        answer: dict[str, Any] = self.client().call("GET", f"/v1/tasks/{task_id}")
        return answer

    def ended(self, task_id: int, timeout: float = 60.0) -> dict[str, Any]:
        return dict(wait_for(f"task {task_id} to end",
                             lambda: (t := self.task(task_id))["state"] in ENDED and t, timeout))

    def html(self, path: str) -> str:
        """A page of the API (with the token), as text."""
        request = urllib.request.Request(self.url + path, headers={"Authorization": f"Bearer {self.token}"})
        with urllib.request.urlopen(request, timeout=30) as answer:
            return str(answer.read().decode("utf-8"))

    def kill(self) -> None:
        """SIGKILL the service (its fleet lives on, as after a crash)."""
        assert self.proc is not None
        self.proc.send_signal(signal.SIGKILL)
        self.proc.wait(timeout=10)

    def stop(self) -> None:
        """SIGTERM the service (it stops its fleet); the fleet taken down by hand if it was killed."""
        if self.proc is not None and self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            try:
                self.proc.wait(timeout=30)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait(timeout=10)
        if (self.root / "cache" / "fleet" / f"{self.name}.json").exists():
            subprocess.run([sys.executable, "-m", "onsite", "fleet", "down", "--fleet-name", self.name],
                           env=self.env, capture_output=True, timeout=60, check=False)
