"""A robot's step events: started, progress every ``PROGRESS_EVERY`` s (the heartbeat), finished.

A progress event says the fraction done, and the seconds and metres left, as the robot's backend
says (Nav2's feedback does); where it says nothing, the fraction is the time since the start over
the skill's expected duration."""

from __future__ import annotations

import asyncio
import time
from collections.abc import Callable
from typing import Any

from onsite.core.skills import Outcome, SkillCall
from onsite.execution.backend import Progress
from onsite.fleet.wire.protocol import Phase, RobotInfo, StepEvent
from onsite.fleet.wire.session import Bridge

PROGRESS_EVERY = 0.5
"""Seconds between progress events of a running call (the coordinator's heartbeat)."""


def asked(said: Callable[[], Progress]) -> Progress:
    """What ``said()`` tells, or nothing when it fails or tells something else (a backend's
    bug must not stop the heartbeat)."""
    try:
        told = said()
    except Exception:
        return Progress()
    return told if isinstance(told, Progress) else Progress()


class StepPublisher:
    """Publishes one robot's step events on its ``events`` key."""

    def __init__(self, bridge: Bridge, key: str, info: RobotInfo) -> None:
        self.bridge, self.key, self.info = bridge, key, info
        self._pub: Any = None

    def declare(self) -> None:
        self._pub = self.bridge.session.declare_publisher(self.key)

    def publish(self, call_id: str, call: SkillCall, phase: Phase, progress: float = 0.0,
                outcome: Outcome | None = None, said: Progress | None = None) -> None:
        if self._pub is None:
            return
        said = said or Progress()
        event = StepEvent(robot=self.info.robot, id=call_id, call=call, phase=phase,
                          progress=1.0 if phase == "finished" else progress,
                          remaining=said.remaining, distance=said.distance, outcome=outcome,
                          time=time.time())
        self._pub.put(event.model_dump_json())

    async def tick(self, call_id: str, call: SkillCall, started: float,
                   said: Callable[[], Progress] = Progress) -> None:
        """Progress events every ``PROGRESS_EVERY`` s until cancelled; ``said()`` is how far
        the robot says the call is."""
        expected = max(self.info.expected.get(call.skill, 0.0), 1e-3)
        while True:
            await asyncio.sleep(PROGRESS_EVERY)
            now = asked(said)
            done = now.done if now.done is not None else (time.time() - started) / expected
            self.publish(call_id, call, "progress", progress=min(0.99, done), said=now)
