"""A robot process's simulated body: each call begun at the world, slept, then completed there.

The effect is applied at the world only when the skill completes; a call cancelled while it
sleeps is aborted at the world, and one whose completion was already sent is seen through (its
outcome reported as the world applied it), so the robot never says less than the world did.
"""

from __future__ import annotations

import asyncio
import logging
from collections.abc import Callable
from typing import Any

from onsite.core.skills import Outcome, SkillCall
from onsite.execution.backend import RobotBackend
from onsite.fleet.protocol import ActPhase, ActReply, ActRequest, Body, new_call_id, world_key
from onsite.fleet.session import Bridge

log = logging.getLogger(__name__)
NO_WORLD = "the simulated world does not answer"


class WorldBackend(RobotBackend):
    """A robot's simulated body in the world process, in real time scaled by ``time_scale``."""

    def __init__(self, bridge: Bridge, fleet: str, robot: str, time_scale: float = 1.0,
                 sleep: Callable[[float], Any] = asyncio.sleep, incarnation: str = ""):
        self.bridge, self.fleet, self.robot = bridge, fleet, robot
        self.time_scale, self._sleep, self.incarnation = time_scale, sleep, incarnation
        self.body: Body | None = None

    async def setup(self) -> None:
        """Join the world (a fresh body at the start room, this incarnation its only one)."""
        from onsite.fleet.protocol import WorldState

        replies = await self.bridge.get(world_key(self.fleet, "join"),
                                        payload=f"{self.robot} {self.incarnation}")
        if not replies:
            log.warning("%s: no world process answers on fleet %s", self.robot, self.fleet)
            return
        self.body = WorldState.model_validate_json(replies[0][1]).bodies.get(self.robot)

    async def execute(self, call: SkillCall) -> Outcome:
        return await self.execute_call(new_call_id(), call)

    async def execute_call(self, call_id: str, call: SkillCall) -> Outcome:
        """Begin the call at the world, take its duration, complete it (abort it if cancelled)."""
        begun = await self._act(call_id, call, "begin")
        if begun is None:
            return Outcome.failure(NO_WORLD, halted=True)
        if not begun.outcome.ok and begun.outcome.halted:
            return begun.outcome
        try:
            await self._sleep(max(begun.outcome.duration, 0.0) * self.time_scale)
        except asyncio.CancelledError:
            await asyncio.shield(self._act(call_id, call, "abort"))
            raise
        completing = asyncio.ensure_future(self._act(call_id, call, "complete"))
        try:
            done = await asyncio.shield(completing)
        except asyncio.CancelledError:  # too late to abort: report what the world applied
            done = await completing
        if done is None:
            return Outcome.failure(NO_WORLD, halted=True)
        return done.outcome.model_copy(update={"duration": begun.outcome.duration})

    async def _act(self, call_id: str, call: SkillCall, phase: ActPhase) -> ActReply | None:
        request = ActRequest(robot=self.robot, call=call, id=call_id, incarnation=self.incarnation,
                             phase=phase)
        replies = await self.bridge.get(world_key(self.fleet, "act"), payload=request.model_dump_json())
        if not replies:
            return None
        reply = ActReply.model_validate_json(replies[0][1])
        if reply.body is not None:
            self.body = reply.body
        return reply
