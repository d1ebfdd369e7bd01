"""ROS 2 processes for the tests: the environment of a domain of the tests' own on loopback
(``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``, never ``ROS_LOCALHOST_ONLY``), simulated ROS 2
robots and driver scripts started in it, every process killed however the test ends.

The test process itself imports no ROS 2 module: ROS 1's tests share it, and ROS 2's message
packages have ROS 1's names (``std_msgs``, ``geometry_msgs``).
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from rosproc import end, wait_for_file  # ROS 1's helpers: the same process handling

HERE = Path(__file__).parent


def ros2_env(domain: int, cache: Path) -> dict[str, str]:
    """A process's environment on ``domain``, discovery on this machine only."""
    env = {k: v for k, v in os.environ.items() if k != "ROS_LOCALHOST_ONLY"}
    env.update({"ROS_DOMAIN_ID": str(domain), "ROS_AUTOMATIC_DISCOVERY_RANGE": "LOCALHOST",
                "ONSITE_CACHE_DIR": str(cache), "PYTHONUNBUFFERED": "1"})
    return env


def domain_of(worker: str) -> int:
    """A domain id for a test worker (``gw0``, ``gw1``, ``master``), apart from other runs'."""
    index = int(worker[2:]) if worker.startswith("gw") and worker[2:].isdigit() else 0
    return 20 + (os.getpid() % 40) * 2 + index % 2


@dataclass
class Ros2Domain:
    """A ROS 2 domain of the tests' own and the processes started in it."""

    logs: Path
    domain: int
    procs: list[subprocess.Popen[bytes]] = field(default_factory=list)

    @property
    def env(self) -> dict[str, str]:
        return ros2_env(self.domain, self.logs / "cache")

    def start(self, name: str, *argv: str) -> subprocess.Popen[bytes]:
        """Start ``argv`` in this domain, its output in ``logs/NAME.log``."""
        with (self.logs / f"{name}.log").open("wb") as out:
            proc = subprocess.Popen(list(argv), stdout=out, stderr=subprocess.STDOUT, env=self.env)
        self.procs.append(proc)
        return proc

    def sim_robot(self, robot: str, time_scale: float, config: Path, *extra: str) -> subprocess.Popen[bytes]:
        """``onsite ros2 sim-robot`` for ``robot``, its config written to ``config`` once it is up."""
        return self.start(f"sim-{robot}-{len(self.procs)}", sys.executable, "-m", "onsite", "ros2",
                          "sim-robot", "--robot", robot, "--time-scale", str(time_scale),
                          "--write-config", str(config), *extra)

    def sim_robots(self, scales: dict[str, float], *extra: str) -> dict[str, Path]:
        """``onsite ros2 sim-robot`` for each robot at its time scale; their configs once written."""
        configs = {r: self.logs / f"{r}-{len(self.procs)}.yaml" for r in scales}
        procs = {r: self.sim_robot(r, scales[r], configs[r], *extra) for r in scales}
        for robot, proc in procs.items():
            wait_for_file(configs[robot], proc)
        return configs

    def drive(self, config: Path, calls: list[dict[str, Any]], *, timeout: float = 60.0,
              robot: str = "robot1") -> dict[str, Any]:
        """Run ``calls`` on the ``ros2`` backend over ``config`` in a process of its own
        (``drive.py``): its setup's error, or each call's outcome, and how long each took."""
        out = subprocess.run([sys.executable, str(HERE / "drive.py"), robot, str(config),
                              json.dumps(calls)], capture_output=True, text=True, env=self.env,
                             timeout=timeout)
        assert out.stdout.strip(), out.stderr
        result: dict[str, Any] = json.loads(out.stdout.strip().splitlines()[-1])
        result["stderr"] = out.stderr
        return result

    def stop(self) -> None:
        end(self.procs)


def wait_until(check: Callable[[], bool], timeout: float) -> None:
    """Return once ``check()`` holds (polled); fail after ``timeout`` seconds."""
    deadline = time.monotonic() + timeout
    while not check():
        assert time.monotonic() < deadline, f"not within {timeout:g} s"
        time.sleep(0.02)
