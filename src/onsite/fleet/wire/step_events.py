"""A robot's step events: started, progress every ``PROGRESS_EVERY`` s (the heartbeat), finished."""

from __future__ import annotations

import asyncio
import time
from typing import Any

from onsite.core.skills import Outcome, SkillCall
from onsite.fleet.wire.protocol import Phase, RobotInfo, StepEvent
from onsite.fleet.wire.session import Bridge

PROGRESS_EVERY = 0.5
"""Seconds between progress events of a running call (the coordinator's heartbeat)."""


class StepPublisher:
    """Publishes one robot's step events on its ``events`` key."""

    def __init__(self, bridge: Bridge, key: str, info: RobotInfo) -> None:
        self.bridge, self.key, self.info = bridge, key, info
        self._pub: Any = None

    def declare(self) -> None:
        self._pub = self.bridge.session.declare_publisher(self.key)

    def publish(self, call_id: str, call: SkillCall, phase: Phase, progress: float = 0.0,
                outcome: Outcome | None = None) -> None:
        if self._pub is None:
            return
        event = StepEvent(robot=self.info.robot, id=call_id, call=call, phase=phase,
                          progress=1.0 if phase == "finished" else progress, outcome=outcome,
                          time=time.time())
        self._pub.put(event.model_dump_json())

    async def tick(self, call_id: str, call: SkillCall, started: float) -> None:
        """Progress events every ``PROGRESS_EVERY`` s until cancelled."""
        expected = max(self.info.expected.get(call.skill, 0.0), 1e-3)
        while True:
            await asyncio.sleep(PROGRESS_EVERY)
            self.publish(call_id, call, "progress", progress=min(0.99, (time.time() - started) / expected))
