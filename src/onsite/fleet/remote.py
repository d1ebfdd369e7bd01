"""A remote robot as a ``RobotBackend``: skill calls over Zenoh, a lost robot detected.

The call's reply is awaited together with the robot's liveliness: when the token drops (the
process was killed, hung past its lease, or closed its session) the call fails at once with
``halted=True``. A call past its deadline is cancelled by the executor (``cancel()``).
"""

from __future__ import annotations

import asyncio
import logging
import uuid
from typing import Any

from onsite.core.skills import Outcome, SkillCall
from onsite.execution.backend import RobotBackend
from onsite.fleet.protocol import CancelRequest, ExecuteReply, ExecuteRequest, robot_key, robot_of
from onsite.fleet.session import Bridge

log = logging.getLogger(__name__)
LOST_GRACE = 1.0
"""Seconds an unanswered call waits for the robot's liveliness to confirm it is gone."""
LOST = "robot lost: its liveliness token dropped (process killed, hung or disconnected)"


class Liveliness:
    """Tracks which robots of a fleet are live; wakes whoever waits on a robot that drops."""

    def __init__(self, bridge: Bridge, fleet: str) -> None:
        import zenoh

        self._put = zenoh.SampleKind.PUT
        self.live: set[str] = set()
        self.lost_at: dict[str, float] = {}
        self._waiters: dict[str, list[asyncio.Future[None]]] = {}
        self.bridge = bridge
        bridge.subscribe(robot_key(fleet, "*", "alive"), self._on_change, liveliness=True)

    def _on_change(self, sample: Any) -> None:
        robot = robot_of(str(sample.key_expr))
        if sample.kind == self._put:
            self.live.add(robot)
            self.lost_at.pop(robot, None)
            return
        self.live.discard(robot)
        self.lost_at[robot] = asyncio.get_running_loop().time()
        log.info("%s lost (liveliness token dropped)", robot)
        for future in self._waiters.pop(robot, []):
            if not future.done():
                future.set_result(None)

    def lost(self, robot: str) -> asyncio.Future[None]:
        """A future that completes when ``robot`` drops (at once if it is not live)."""
        future: asyncio.Future[None] = asyncio.get_running_loop().create_future()
        if robot not in self.live:
            future.set_result(None)
        else:
            self._waiters.setdefault(robot, []).append(future)
        return future


class RemoteRobotBackend(RobotBackend):
    """Executes skill calls on a robot process of the fleet."""

    def __init__(self, bridge: Bridge, fleet: str, robot: str, liveliness: Liveliness,
                 timeout: float = 3600.0) -> None:
        self.bridge, self.fleet, self.robot = bridge, fleet, robot
        self.liveliness, self.timeout = liveliness, timeout
        self._current: str | None = None

    async def execute(self, call: SkillCall) -> Outcome:
        request = ExecuteRequest(id=uuid.uuid4().hex[:12], call=call)
        self._current = request.id
        reply: asyncio.Future[list[tuple[str, str]]] = asyncio.ensure_future(self.bridge.get(
            robot_key(self.fleet, self.robot, "execute"), payload=request.model_dump_json(),
            timeout=self.timeout))
        lost = self.liveliness.lost(self.robot)
        try:
            either: list[asyncio.Future[Any]] = [reply, lost]
            await asyncio.wait(either, return_when=asyncio.FIRST_COMPLETED)
        finally:
            lost.cancel()
            answered = reply.done()
            if not answered:
                reply.cancel()
        if not answered:
            return Outcome.failure(LOST, halted=True)
        replies = reply.result()
        if not replies:  # the query ended unanswered: its robot's session ended or it restarted
            gone = self.liveliness.lost(self.robot)
            await asyncio.wait([gone], timeout=LOST_GRACE)
            confirmed = gone.done()
            gone.cancel()
            return Outcome.failure(LOST if confirmed else "no answer from the robot", halted=True)
        return ExecuteReply.model_validate_json(replies[0][1]).outcome

    async def cancel(self) -> None:
        """Ask the robot to abort the call in progress (it may be hung and never hear it)."""
        if self._current is not None:
            message = CancelRequest(id=self._current)
            self.bridge.session.put(robot_key(self.fleet, self.robot, "cancel"),
                                    message.model_dump_json())
