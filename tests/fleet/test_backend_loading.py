"""Loading a user's backend: every failure (durations, setup, a setup that hangs) is one line."""

from __future__ import annotations

import os
import signal
import subprocess
import time
from pathlib import Path

import pytest
from fleetproc import LocalFleet, own_knowledge

from onsite.core.skills import Skill
from onsite.errors import UsageError
from onsite.fleet.robot.robot_backends import backend_expected
from onsite.fleet.robot.robot_process import user_backend

HERE = Path(__file__).parent


@pytest.fixture
def user_env(new_fleet: LocalFleet) -> LocalFleet:
    new_fleet.env["PYTHONPATH"] = os.pathsep.join([str(HERE), new_fleet.env.get("PYTHONPATH", "")])
    return new_fleet


def serve(fleet: LocalFleet, backend: str, *extra: str) -> tuple[subprocess.Popen[bytes], Path]:
    """A robot process that is its own hub, serving ``backend``; and its log."""
    proc = fleet.start("robot1", "robot", "serve", "--robot", "robot1", "--fleet-name", fleet.name,
                       "--listen", fleet.endpoint, "--knowledge",
                       str(own_knowledge(fleet, "robot1")), "--backend", backend,
                       "--scenario", "paper_house", *extra)  # the tables' places have no positions
    return proc, fleet.procs[-1][2]


@pytest.mark.parametrize(("spec", "message"), [
    ("toy_robots:EndlessRobot", r"expected\[navigation\]: Input should be a finite number"),
    ("toy_robots:WordyRobot", r"expected\[navigation\]: Input should be a valid number"),
    ("toy_robots:SecretiveRobot", r"its expected durations failed \(RuntimeError: not calibrated\)"),
])
def test_expected_durations_that_are_not_finite_seconds_are_refused(
        monkeypatch: pytest.MonkeyPatch, spec: str, message: str) -> None:
    monkeypatch.syspath_prepend(str(HERE))
    with pytest.raises(UsageError, match=message) as err:
        backend_expected(user_backend(spec, "robot1"), spec, 60.0)
    assert err.value.param == "backend" and "\n" not in str(err.value)


def test_expected_durations_default_to_the_given_seconds(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.syspath_prepend(str(HERE))
    expected = backend_expected(user_backend("toy_robots:CountingRobot", "robot1"), "x", 60.0)
    assert expected[Skill.NAVIGATION] == 5.0 and expected[Skill.PICK] == 60.0


def _errors(log: Path) -> list[str]:
    text = log.read_text()
    assert "Traceback" not in text, text
    return [ln for ln in text.splitlines() if ln.startswith("error: ")]


def test_a_connection_refused_in_setup_is_one_line_about_the_setup(user_env: LocalFleet) -> None:
    proc, log = serve(user_env, "toy_robots:UnreachableRobot")
    assert proc.wait(timeout=60) == 1
    assert _errors(log) == ["error: robot robot1: its backend's setup failed (ConnectionError: robot "
                            "refused the connection)"]


def test_a_setup_past_its_deadline_is_one_line_and_the_process_ends(user_env: LocalFleet) -> None:
    proc, log = serve(user_env, "toy_robots:HangingSetupRobot", "--setup-timeout", "1")
    assert proc.wait(timeout=60) == 2
    assert _errors(log) == ["error: --setup-timeout: robot robot1: its backend's setup did not finish "
                            "within 1 s; check that the robot is reachable, or allow it longer"]


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_a_hanging_setup_is_said_and_a_signal_ends_the_process(user_env: LocalFleet,
                                                                sig: signal.Signals) -> None:
    proc, log = serve(user_env, "toy_robots:HangingSetupRobot")
    deadline = time.monotonic() + 60
    while "has not finished after" not in log.read_text():
        assert proc.poll() is None and time.monotonic() < deadline, log.read_text()
        time.sleep(0.2)
    proc.send_signal(sig)
    assert proc.wait(timeout=20) == 0
    assert "stopped before its backend's setup finished" in log.read_text()
    assert _errors(log) == []
