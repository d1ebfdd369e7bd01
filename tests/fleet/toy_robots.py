"""Users' robot backends for the tests, loaded by robot processes with ``--backend toy_robots:X``."""

from __future__ import annotations

import asyncio
import threading

from onsite.core.skills import Outcome, Skill, SkillCall
from onsite.execution.backend import BlockingRobotBackend, RobotBackend


class CountingRobot(BlockingRobotBackend):
    """Succeeds at everything but picking a ``rock``; says how many calls it has run."""

    def __init__(self, robot: str) -> None:
        self.robot, self.calls = robot, 0
        self.expected = {Skill.NAVIGATION: 5.0}

    def execute(self, call: SkillCall) -> Outcome:
        self.calls += 1
        if call.skill is Skill.PICK and call.argument == "rock":
            return Outcome.failure(f"too heavy (call {self.calls})")
        return Outcome.success()


class PoseEchoRobot(BlockingRobotBackend):
    """Answers each call with the target pose it received, as JSON in the reason."""

    def __init__(self, robot: str) -> None:
        self.robot = robot

    def execute(self, call: SkillCall) -> Outcome:
        return Outcome.failure(call.pose.model_dump_json() if call.pose else "no pose")


class StuckRobot(RobotBackend):
    """Never finishes a call until cancelled."""

    def __init__(self, robot: str) -> None:
        self.robot = robot

    async def execute(self, call: SkillCall) -> Outcome:
        await asyncio.Event().wait()
        return Outcome.success()


class NotARobot:
    """Not a backend at all."""

    def __init__(self, robot: str) -> None:
        self.robot = robot


class BrokenRobot(BlockingRobotBackend):
    """A backend whose constructor fails (its arm is not connected)."""

    def __init__(self, robot: str) -> None:
        raise RuntimeError("no arm")

    def execute(self, call: SkillCall) -> Outcome:
        return Outcome.success()


class _Willing(BlockingRobotBackend):
    """Succeeds at every call; what differs is its setup."""

    def __init__(self, robot: str) -> None:
        self.robot = robot

    def execute(self, call: SkillCall) -> Outcome:
        return Outcome.success()


class UnreachableRobot(_Willing):
    """A backend whose robot refuses the connection in setup."""

    def setup(self) -> None:
        raise ConnectionError("robot refused the connection")


class HangingSetupRobot(_Willing):
    """A backend whose setup never returns (its robot never answers)."""

    def setup(self) -> None:
        threading.Event().wait()


class EndlessRobot(CountingRobot):
    """Expects a navigation to take forever."""

    def __init__(self, robot: str) -> None:
        super().__init__(robot)
        self.expected = {Skill.NAVIGATION: float("inf")}


class WordyRobot(CountingRobot):
    """Says how long a navigation takes in words."""

    def __init__(self, robot: str) -> None:
        super().__init__(robot)
        self.expected = {"navigation": "slow"}  # type: ignore[dict-item]


class SecretiveRobot(CountingRobot):
    """Whose expected durations fail when asked."""

    @property
    def expected(self) -> dict[Skill, float]:
        raise RuntimeError("not calibrated")

    @expected.setter
    def expected(self, value: dict[Skill, float]) -> None:
        pass


class TaughtRobot(BlockingRobotBackend):
    """A robot in a small home of its own: the apple is in its kitchen. It drives to any place
    it is sent to, sees what is there, picks what it saw and puts down what it holds."""

    def __init__(self, robot: str) -> None:
        self.robot, self.here, self.seen, self.holding = robot, "", set[str](), set[str]()
        self.things = {"kitchen": {"apple"}}
        self.placed: list[tuple[str, str]] = []

    def execute(self, call: SkillCall) -> Outcome:
        if call.skill is Skill.NAVIGATION:
            self.here, self.seen = call.argument, set()
            return Outcome.success()
        if call.skill is Skill.OBJECT_DETECTION:
            found = call.argument in self.things.get(self.here, set())
            self.seen |= {call.argument} if found else set()
            return Outcome.success() if found else Outcome.failure(f"no {call.argument} here")
        if call.skill is Skill.PICK and call.argument in self.seen:
            self.things[self.here].discard(call.argument)
            self.holding.add(call.argument)
            return Outcome.success()
        if call.skill is Skill.PLACE and self.holding:
            self.placed += [(o, self.here) for o in sorted(self.holding)]
            self.holding.clear()
            return Outcome.success()
        return Outcome.failure(f"cannot {call.skill.value} {call.argument} here")
