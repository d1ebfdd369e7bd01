"""A robot process's simulated body: each call begun at the world, slept, then completed there.

The effect is applied at the world only when the skill completes: the world answers the begin
(outcome, duration, the body once done, the objects moved reserved for this call), so the
completion is one message that needs no answer, sent in order after the begin; a call
cancelled while it sleeps is aborted at the world.
"""

from __future__ import annotations

import asyncio
import logging
import time
from collections.abc import Callable
from typing import Any

from onsite.core.skills import Outcome, SkillCall
from onsite.execution.backend import RobotBackend, Whereabouts
from onsite.fleet.wire.protocol import ActPhase, ActReply, ActRequest, Body, new_call_id, world_key
from onsite.fleet.wire.session import Bridge

log = logging.getLogger(__name__)
NO_WORLD = "the simulated world does not answer"
TIMER_SLACK = 0.001
"""The event loop's timers wake on whole milliseconds (epoll's timeout): up to 1 ms late."""


async def precise_sleep(seconds: float) -> None:
    """Sleep ``seconds`` to within microseconds: on the loop's timer but for its last
    millisecond, then blocking for the rest (a skill's time is not overshot by the timer)."""
    until = time.monotonic() + seconds
    if seconds > TIMER_SLACK:
        await asyncio.sleep(seconds - TIMER_SLACK)
    rest = until - time.monotonic()
    if rest > 0:
        time.sleep(rest)


class WorldBackend(RobotBackend):
    """A robot's simulated body in the world process, in real time scaled by ``time_scale``."""

    def __init__(self, bridge: Bridge, fleet: str, robot: str, time_scale: float = 1.0,
                 sleep: Callable[[float], Any] = precise_sleep, incarnation: str = ""):
        self.bridge, self.fleet, self.robot = bridge, fleet, robot
        self.time_scale, self._sleep, self.incarnation = time_scale, sleep, incarnation
        self.body: Body | None = None
        self._done_pub: Any = None
        self._act_querier: Any = None

    async def setup(self) -> None:
        """Join the world (a fresh body at the start room, this incarnation its only one)."""
        from onsite.fleet.wire.protocol import WorldState

        self._act_querier = self.bridge.querier(world_key(self.fleet, "act"))
        self._done_pub = self.bridge.session.declare_publisher(world_key(self.fleet, "done"))
        world: set[str] = set()
        replies = await self.bridge.get(world_key(self.fleet, "join"),
                                        payload=f"{self.robot} {self.incarnation}", repliers=world)
        if not replies:
            log.warning("%s: no world process answers on fleet %s", self.robot, self.fleet)
            return
        if await self.bridge.linked(world):
            log.warning("%s: the world is reached only through the router", self.robot)
        self.body = WorldState.model_validate_json(replies[0][1]).bodies.get(self.robot)

    def whereabouts(self) -> Whereabouts:
        """Where the body is and what it holds, as the world last said."""
        if self.body is None:
            return Whereabouts()
        return Whereabouts(self.body.room, tuple(self.body.held))

    async def execute(self, call: SkillCall) -> Outcome:
        return await self.execute_call(new_call_id(), call)

    async def execute_call(self, call_id: str, call: SkillCall, since: float | None = None) -> Outcome:
        """Begin the call at the world, take its duration from ``since`` (when the call arrived,
        monotonic; default now), complete it (abort it if cancelled)."""
        started = time.monotonic() if since is None else since
        begun = await self._act(call_id, call, "begin")
        if begun is None:
            return Outcome.failure(NO_WORLD, halted=True)
        if not begun.outcome.ok and begun.outcome.halted:
            return begun.outcome
        took = time.monotonic() - started  # the skill's time runs from the call, not the answer
        try:
            await self._sleep(max(max(begun.outcome.duration, 0.0) * self.time_scale - took, 0.0))
        except asyncio.CancelledError:
            self._done(call_id, call, "abort")
            raise
        self._done(call_id, call, "complete")  # no await since the sleep: it cannot be cancelled
        self.body = begun.body
        return begun.outcome

    def _request(self, call_id: str, call: SkillCall, phase: ActPhase) -> str:
        return ActRequest(robot=self.robot, call=call, id=call_id, incarnation=self.incarnation,
                          phase=phase).model_dump_json()

    def _done(self, call_id: str, call: SkillCall, phase: ActPhase) -> None:
        if self._done_pub is None:  # a declared publisher keeps its routes: a cheaper put
            self._done_pub = self.bridge.session.declare_publisher(world_key(self.fleet, "done"))
        self._done_pub.put(self._request(call_id, call, phase))

    async def _act(self, call_id: str, call: SkillCall, phase: ActPhase) -> ActReply | None:
        if self._act_querier is None:
            self._act_querier = self.bridge.querier(world_key(self.fleet, "act"))
        answer = await self.bridge.first_reply(self._act_querier, self._request(call_id, call, phase))
        return None if answer is None else ActReply.model_validate_json(answer)
