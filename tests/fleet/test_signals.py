"""Every long-running fleet command ends on SIGTERM or SIGINT at any moment (starting up, idle,
mid-call), within seconds, with no traceback; a robot stopped mid-call answers the call."""

from __future__ import annotations

import asyncio
import signal
import subprocess
import time
from pathlib import Path

import pytest
from fleetcheck import DEMO, coordinator, strike_at
from fleetproc import LocalFleet

SIGNALS = [signal.SIGTERM, signal.SIGINT]
SCALE = "0.03"
"""The robots' time scale: a navigation lasts about half a second, long enough to be signalled in."""
ENDS_WITHIN = 5.0
"""Seconds a signalled process may take to end: past it, it hangs."""


def _ended(proc: subprocess.Popen[bytes], sig: signal.Signals, log: Path) -> tuple[float, str]:
    """Send ``sig``; how long ``proc`` took to end, and its output."""
    proc.send_signal(sig)
    struck = time.monotonic()
    proc.wait(timeout=30)
    return time.monotonic() - struck, log.read_text(errors="replace")


def _log(fleet: LocalFleet, proc: subprocess.Popen[bytes]) -> Path:
    found: Path = next(log for _, p, log in fleet.procs if p is proc)
    return found


def _starting(proc: subprocess.Popen[bytes], within: float = 30.0) -> None:
    """Return once ``proc`` is opening its Zenoh session (Zenoh's library is loaded lazily, at
    that point of the start-up)."""
    maps = Path(f"/proc/{proc.pid}/maps")
    deadline = time.monotonic() + within
    while "zenoh" not in maps.read_text(errors="replace"):
        assert proc.poll() is None and time.monotonic() < deadline, "never opened its session"
        time.sleep(0.01)


@pytest.mark.parametrize("sig", SIGNALS)
@pytest.mark.parametrize("moment", ["start-up", "idle", "mid-call"])
def test_a_robot_process_ends_on_a_signal_at_any_moment(new_fleet: LocalFleet, moment: str,
                                                       sig: signal.Signals) -> None:
    if moment != "start-up":
        new_fleet.world()
    robot = new_fleet.robot("robot1", "--time-scale", SCALE)
    run = None
    if moment == "start-up":  # waiting for a hub that is not there yet
        _starting(robot)
    else:
        new_fleet.start("robot2", "robot", "serve", "--robot", "robot2", "--fleet-name",
                        new_fleet.name, "--connect", new_fleet.endpoint, "--knowledge",
                        "paper_tables", "--time-scale", SCALE)
        new_fleet.wait(["robot1", "robot2"])
    if moment == "mid-call":
        run = coordinator(new_fleet, DEMO, "--model", "scripted")
        asyncio.run(strike_at(new_fleet, run, "navigation", None))
    took, log = _ended(robot, sig, _log(new_fleet, robot))
    if run is not None:
        out, err = run.communicate(timeout=60)
        assert "robot1" in out and "Traceback" not in err, err  # the run ended and said so
    assert took < ENDS_WITHIN and robot.returncode >= 0, log  # it ended itself, not killed
    assert "Traceback" not in log


@pytest.mark.parametrize("sig", SIGNALS)
@pytest.mark.parametrize("moment", ["start-up", "idle"])
def test_the_world_process_ends_on_a_signal(new_fleet: LocalFleet, moment: str,
                                            sig: signal.Signals) -> None:
    world = new_fleet.world()
    if moment == "idle":
        new_fleet.wait([])
    else:
        _starting(world)
    took, log = _ended(world, sig, _log(new_fleet, world))
    assert took < ENDS_WITHIN and world.returncode >= 0, log
    assert "Traceback" not in log
