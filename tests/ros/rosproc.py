"""A private ROS master for the tests (``roscore -p FREEPORT`` on loopback) and the simulated
ROS robots started against it, every process killed however the test ends."""

from __future__ import annotations

import contextlib
import os
import shutil
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field
from pathlib import Path

from fleetproc import free_port

from onsite.ros.runtime import master_alive

ROSCORE = shutil.which("roscore")


def ros_env(port: int) -> dict[str, str]:
    """The environment of a process on the master at ``port`` (loopback only)."""
    return {"ROS_MASTER_URI": f"http://127.0.0.1:{port}", "ROS_IP": "127.0.0.1",
            "ROS_HOSTNAME": "127.0.0.1"}


@dataclass
class RosMaster:
    """A roscore of the test's own and the processes started against it."""

    logs: Path
    port: int = field(default_factory=free_port)
    procs: list[subprocess.Popen[bytes]] = field(default_factory=list)

    @property
    def env(self) -> dict[str, str]:
        return {**os.environ, **ros_env(self.port), "ROS_LOG_DIR": str(self.logs / "ros"),
                "ROS_HOME": str(self.logs / "ros")}

    def start(self, name: str, *argv: str) -> subprocess.Popen[bytes]:
        """Start ``argv`` with this master's environment, its output in ``logs/NAME.log``."""
        with (self.logs / f"{name}.log").open("wb") as out:
            proc = subprocess.Popen(list(argv), stdout=out, stderr=subprocess.STDOUT, env=self.env)
        self.procs.append(proc)
        return proc

    def up(self, timeout: float = 30.0, core: str = "roscore", tries: int = 3) -> RosMaster:
        """Start roscore (or ``rosmaster``, the master alone: it starts faster) and wait until
        it answers; on another free port when its port was taken meanwhile (it exits at once)."""
        assert ROSCORE is not None
        argv = [ROSCORE] if core == "roscore" else [str(Path(ROSCORE).with_name("rosmaster")), "--core"]
        deadline = time.monotonic() + timeout
        for _ in range(tries):
            self.core = self.start(core, *argv, "-p", str(self.port))
            with _env(ros_env(self.port)):
                while self.core.poll() is None and not master_alive(0.5):
                    assert time.monotonic() < deadline, "roscore never came up"
                    time.sleep(0.1)
            if self.core.poll() is None:
                return self
            self.port = free_port()
        raise AssertionError(f"roscore exited {tries} times (see {self.logs / core}.log)")

    def sim_robot(self, robot: str, time_scale: float, config: Path, *extra: str) -> subprocess.Popen[bytes]:
        """``onsite ros sim-robot`` for ``robot``, its config written to ``config``."""
        return self.start(f"sim-{robot}", sys.executable, "-m", "onsite", "ros", "sim-robot",
                          "--robot", robot, "--time-scale", str(time_scale), "--write-config",
                          str(config), *extra)

    def kill_master(self) -> None:
        """SIGKILL roscore with its rosmaster and rosout (roslaunch starts them in sessions of
        their own, so they are found as its children)."""
        kill_tree(self.core)

    def stop(self) -> None:
        """Kill every process with its children (the master's last) and reap them."""
        for proc in reversed(self.procs):
            kill_tree(proc)


def end(procs: list[subprocess.Popen[bytes]]) -> None:
    """SIGTERM ``procs`` (a ROS node leaves the master cleanly), SIGKILL what is left."""
    for proc in procs:
        if proc.poll() is None:
            proc.terminate()
    for proc in procs:
        with contextlib.suppress(subprocess.TimeoutExpired):
            proc.wait(timeout=5)
        kill_tree(proc)


def children(pid: int) -> list[int]:
    """The PIDs whose parent is ``pid`` (read from /proc)."""
    found = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        with contextlib.suppress(OSError, IndexError, ValueError):
            if int(stat.read_text().rsplit(")", 1)[1].split()[1]) == pid:
                found.append(int(stat.parent.name))
    return found


def kill_tree(proc: subprocess.Popen[bytes]) -> None:
    """SIGKILL ``proc`` and its children, and reap it."""
    for pid in [*children(proc.pid), proc.pid]:
        with contextlib.suppress(ProcessLookupError):
            os.kill(pid, signal.SIGKILL)
    with contextlib.suppress(subprocess.TimeoutExpired):
        proc.wait(timeout=10)


@contextlib.contextmanager
def _env(values: dict[str, str]):  # type: ignore[no-untyped-def]
    old = {k: os.environ.get(k) for k in values}
    os.environ.update(values)
    try:
        yield
    finally:
        for k, v in old.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def wait_for_file(path: Path, proc: subprocess.Popen[bytes], timeout: float = 30.0) -> None:
    """Wait until ``proc`` has written ``path`` (its death fails the test)."""
    deadline = time.monotonic() + timeout
    while not path.exists():
        assert proc.poll() is None, f"the process writing {path} died"
        assert time.monotonic() < deadline, f"{path} was never written"
        time.sleep(0.05)
