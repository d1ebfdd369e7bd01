"""A user's backend in a robot process that is its own hub: results, deadlines, cancel, bad specs."""

from __future__ import annotations

import asyncio
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from fleetproc import LocalFleet, own_knowledge

from onsite.core.skills import Pose, Skill, SkillCall
from onsite.errors import UsageError
from onsite.fleet.robot.robot_backends import robot_backend_forms
from onsite.fleet.robot.robot_process import RobotOptions, check_own_knowledge, user_backend
from onsite.fleet.run.remote import Liveliness, RemoteRobotBackend
from onsite.fleet.wire.discovery import query_robots, robot_statuses, wait_for_robots
from onsite.fleet.wire.protocol import StepEvent, robot_key
from onsite.fleet.wire.session import Bridge, Endpoints, close_session, open_session, text

HERE = Path(__file__).parent


@pytest.fixture
def user_env(new_fleet: LocalFleet) -> LocalFleet:
    new_fleet.env["PYTHONPATH"] = os.pathsep.join([str(HERE), new_fleet.env.get("PYTHONPATH", "")])
    return new_fleet


def serve(fleet: LocalFleet, robot: str, backend: str) -> subprocess.Popen[bytes]:
    """A robot process that listens itself (the hub): no world process needed."""
    process: subprocess.Popen[bytes] = fleet.start(
        robot, "robot", "serve", "--robot", robot, "--fleet-name", fleet.name, "--listen",
        fleet.endpoint, "--knowledge", str(own_knowledge(fleet, robot)), "--backend", backend,
        "--scenario", "paper_house")  # the paper's tables have no positions: the scenario's rooms
    return process


class SeenLiveliness(Liveliness):
    """Liveliness that also sets ``seen`` once a robot's token has arrived."""

    def __init__(self, bridge: Bridge, fleet: str) -> None:
        self.seen = asyncio.Event()
        super().__init__(bridge, fleet)

    def _on_change(self, sample: Any) -> None:
        super()._on_change(sample)
        if self.live:
            self.seen.set()


def finished_events(bridge: Bridge, fleet: str, robot: str) -> asyncio.Queue[StepEvent]:
    """The robot's ``finished`` step events, published once it is free again."""
    queue: asyncio.Queue[StepEvent] = asyncio.Queue()

    def on_event(sample: Any) -> None:
        event = StepEvent.model_validate_json(text(sample.payload))
        if event.phase == "finished":
            queue.put_nowait(event)

    bridge.subscribe(robot_key(fleet, robot, "events"), on_event)
    return queue


async def calls_on(fleet: LocalFleet, robot: str, calls: list[SkillCall],
                   cancel_after: float | None = None) -> tuple[list[str], float, bool]:
    session = None
    for _ in range(200):  # the robot is the hub: wait until it listens
        try:
            session = open_session(Endpoints(connect=(fleet.endpoint,)))
            break
        except Exception:
            await asyncio.sleep(0.2)
    assert session is not None, "the robot process never listened"
    bridge = Bridge(session, asyncio.get_running_loop())
    try:
        await wait_for_robots(bridge, fleet.name, [robot], timeout=60)
        info = (await query_robots(bridge, fleet.name, [robot]))[robot][0]
        liveliness = SeenLiveliness(bridge, fleet.name)
        backend = RemoteRobotBackend(bridge, fleet.name, robot, liveliness)
        finished = finished_events(bridge, fleet.name, robot)
        await asyncio.wait_for(liveliness.seen.wait(), timeout=30)  # the robot's token arrived
        reasons = []
        for call in calls:
            try:
                outcome = await asyncio.wait_for(backend.execute(call), timeout=cancel_after)
                reasons.append(outcome.reason or "ok")
            except TimeoutError:
                await backend.cancel()
                reasons.append("timed out")
        for _ in calls:  # every call has ended on the robot (a cancelled one too)
            await asyncio.wait_for(finished.get(), timeout=30)
        busy = (await robot_statuses(bridge, fleet.name))[robot].busy
        return reasons, info.expected[Skill.NAVIGATION], busy
    finally:
        close_session(session)


def test_a_users_blocking_backend_executes_calls_and_reports_its_durations(user_env: LocalFleet) -> None:
    serve(user_env, "robot1", "toy_robots:CountingRobot")
    calls = [SkillCall(skill=Skill.NAVIGATION, argument="kitchen"),
             SkillCall(skill=Skill.PICK, argument="rock")]
    reasons, expected, busy = asyncio.run(calls_on(user_env, "robot1", calls))
    assert reasons == ["ok", "too heavy (call 2)"] and expected == 5.0 and not busy


def test_a_navigation_pose_reaches_the_users_backend(user_env: LocalFleet) -> None:
    """The target pose crosses the fleet protocol to the backend in the robot process."""
    serve(user_env, "robot1", "toy_robots:PoseEchoRobot")
    target = Pose(x=9.25, y=-2.5, yaw=1.5)
    calls = [SkillCall(skill=Skill.NAVIGATION, argument="kitchen", pose=target),
             SkillCall(skill=Skill.NAVIGATION, argument="dining")]
    reasons, _, _ = asyncio.run(calls_on(user_env, "robot1", calls))
    assert [Pose.model_validate_json(r) if r != "no pose" else None for r in reasons] == [
        target, None]


def test_a_call_past_its_deadline_is_cancelled_on_the_robot(user_env: LocalFleet) -> None:
    serve(user_env, "robot1", "toy_robots:StuckRobot")
    calls = [SkillCall(skill=Skill.PICK, argument="apple")]
    reasons, expected, busy = asyncio.run(calls_on(user_env, "robot1", calls, cancel_after=0.5))
    assert reasons == ["timed out"] and expected == 60.0  # no expected durations: the default
    assert not busy  # the cancel reached the robot, which is free again


def test_a_backend_that_is_not_one_stops_the_process_with_one_line(user_env: LocalFleet) -> None:
    proc = serve(user_env, "robot1", "toy_robots:NotARobot")
    assert proc.wait(timeout=60) == 2
    log = next(log for _, p, log in user_env.procs if p is proc).read_text()
    assert "not a RobotBackend or BlockingRobotBackend" in log and "Traceback" not in log


@pytest.mark.parametrize(("spec", "message"), [
    ("toy_robots:Missing", "cannot import toy_robots:Missing"),
    ("toy_robots", "unknown robot backend 'toy_robots': use one of simulated, ros1, ros2, or module:Class"),
    ("toy_robots:NotARobot", "is not a RobotBackend or BlockingRobotBackend subclass"),
    ("toy_robots:BrokenRobot", r"BrokenRobot\('robot1'\) failed \(RuntimeError: no arm\)"),
    ("simulated", "runs against a world process")])
def test_a_bad_backend_spec_says_what_to_give(monkeypatch: pytest.MonkeyPatch, spec: str,
                                              message: str) -> None:
    monkeypatch.syspath_prepend(str(HERE))
    with pytest.raises(UsageError, match=message) as err:
        user_backend(spec, "robot1")
    assert err.value.param == "backend" and "\n" not in str(err.value)
    assert user_backend("toy_robots:CountingRobot", "robot7").robot == "robot7"


def test_a_backend_is_checked_before_it_is_called(monkeypatch: pytest.MonkeyPatch) -> None:
    called: list[str] = []
    monkeypatch.setattr("os.system", lambda command: called.append(command))
    with pytest.raises(UsageError, match="is not a RobotBackend"):
        user_backend("os:system", "robot1")
    assert called == []


def test_robot_backends_are_listed_without_importing_them() -> None:
    code = ("import sys; from onsite.fleet.robot.robot_backends import robot_backend_forms;"
            " print(robot_backend_forms(), 'onsite.fleet.world.world_process' in sys.modules)")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.split("] ")[1].strip() == "False"
    assert robot_backend_forms() == ["simulated", "ros1", "ros2", "module:Class"]


@pytest.mark.parametrize("knowledge", [None, "learned", "learned:5", "paper_tables"])
def test_a_real_robot_without_its_own_knowledge_refuses_to_start(
        capsys: pytest.CaptureFixture[str], knowledge: str | None) -> None:
    """Any backend but the simulated one: no knowledge made from the scenario's truth."""
    from helpers import cli_one_line_error

    given = ["--knowledge", knowledge] if knowledge else []
    line = cli_one_line_error(capsys, "robot", "serve", "--robot", "robot1", "--backend",
                              "toy_robots:CountingRobot", *given)
    assert "--knowledge FILE, --observations FILE or --bag PATH" in line
    options = RobotOptions(robot="robot1", scenario="paper_house", endpoints=Endpoints(),
                           knowledge=knowledge, backend="toy_robots:CountingRobot")
    with pytest.raises(UsageError, match="a real robot needs its own knowledge") as err:
        check_own_knowledge(options)
    assert err.value.param == "knowledge"


def test_the_simulated_robot_learns_from_the_scenario_and_a_real_one_from_its_own(
        tmp_path: Path) -> None:
    def options(**given: Any) -> RobotOptions:
        return RobotOptions(robot="robot1", scenario="paper_house", endpoints=Endpoints(), **given)

    for sim in (None, "simulated"):
        check_own_knowledge(options(backend=sim))  # learned from the scenario: a simulation choice
    real = "toy_robots:CountingRobot"
    log = tmp_path / "robot1.jsonl"
    check_own_knowledge(options(backend=real, knowledge=str(tmp_path / "robot1.json")))
    check_own_knowledge(options(backend=real, observations=log))
