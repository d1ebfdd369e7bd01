"""A robot as a process: announces itself, answers for its knowledge, executes skill calls.

The robot's knowledge never leaves it except through its answers. One call runs at a time;
progress and the final outcome go out as step events, the outcome also as the query's reply.
"""

from __future__ import annotations

import asyncio
import logging
import time
from typing import Any

from onsite.core.skills import Outcome
from onsite.errors import UsageError
from onsite.execution.backend import RobotBackend
from onsite.fleet.protocol import (
    CancelRequest,
    ExecuteReply,
    ExecuteRequest,
    Phase,
    RobotInfo,
    RobotMap,
    RobotStatus,
    StepEvent,
    robot_key,
)
from onsite.fleet.session import Bridge, text
from onsite.knowledge import RobotKnowledge

log = logging.getLogger(__name__)
PROGRESS_EVERY = 0.5
"""Seconds between progress events of a running call."""


class RobotServer:
    """Serves one robot on a fleet: liveliness token, queryables, execution, events."""

    def __init__(self, bridge: Bridge, fleet: str, info: RobotInfo, knowledge: RobotKnowledge,
                 backend: RobotBackend):
        self.bridge, self.fleet, self.info = bridge, fleet, info
        self.knowledge, self.backend = knowledge, backend
        self.status = RobotStatus(robot=info.robot)
        self._running: tuple[str, asyncio.Task[Outcome]] | None = None
        self._cancelled: dict[str, str] = {}
        self._token: Any = None
        self._events: Any = None
        self._cancels: set[asyncio.Task[None]] = set()

    def key(self, leaf: str) -> str:
        return robot_key(self.fleet, self.info.robot, leaf)

    async def start(self) -> None:
        """Refuse a duplicate id, connect the backend, then declare everything and go live."""
        if await self.bridge.get(self.key("alive"), liveliness=True, timeout=1.0):
            raise UsageError(f"robot {self.info.robot} is already live on fleet {self.fleet}: stop "
                             "that process or give another --robot id")
        await self.backend.setup()
        self._events = self.bridge.session.declare_publisher(self.key("events"))
        self.bridge.queryable(self.key("*"), self._answer)
        self.bridge.subscribe(self.key("cancel"), self._on_cancel)
        self._token = self.bridge.session.liveliness().declare_token(self.key("alive"))
        log.info("robot %s live on fleet %s", self.info.robot, self.fleet)

    async def stop(self) -> None:
        """Leave the fleet: token first (the coordinator sees it at once), then the backend."""
        if self._token is not None:
            self._token.undeclare()
        if self._running is not None:
            self._running[1].cancel()
        self.bridge.close()
        await self.backend.close()

    def answers(self) -> dict[str, str]:
        """The JSON answer of every queryable leaf but ``execute``."""
        i = self.info
        return {
            "info": i.model_dump_json(),
            "knowledge": self.knowledge.model_dump_json(),
            "skills": _json([s.value for s in i.skills]),
            "places": _json(i.places),
            "map": RobotMap(zone=i.zone, rooms=i.rooms).model_dump_json(),
            "start": _json(i.spec.start),
            "gather": _json(i.zone.gather),
            "status": self.status.model_dump_json(),
        }

    async def _answer(self, query: Any) -> None:
        leaf = str(query.key_expr).rsplit("/", 1)[-1]
        if leaf == "execute":
            reply = await self._execute(ExecuteRequest.model_validate_json(text(query.payload)))
            query.reply(self.key(leaf), reply.model_dump_json())
            return
        answer = self.answers().get(leaf)
        if answer is not None:
            query.reply(self.key(leaf), answer)

    async def _execute(self, request: ExecuteRequest) -> ExecuteReply:
        started = time.time()
        if self._running is not None:
            busy = Outcome.failure(f"busy: {self.info.robot} is executing call {self._running[0]}")
            return ExecuteReply(id=request.id, outcome=busy, started=started, ended=time.time())
        task = asyncio.create_task(self.backend.execute(request.call))
        self._running = (request.id, task)
        self.status = RobotStatus(robot=self.info.robot, busy=True, call=request.call, since=started,
                                  calls=self.status.calls + 1)
        self._publish(request, "started")
        ticker = asyncio.create_task(self._progress(request, started))
        try:
            outcome = await task
        except asyncio.CancelledError:
            outcome = Outcome.failure(f"cancelled: {self._cancelled.pop(request.id, 'robot stopping')}")
        except Exception as err:  # a backend's bug fails the call, not the robot process
            log.warning("%s: backend failed on %s: %s", self.info.robot, request.call, err)
            outcome = Outcome.failure(f"backend error: {err}")
        finally:
            ticker.cancel()
            self._running = None
            self.status = RobotStatus(robot=self.info.robot, calls=self.status.calls)
        self._publish(request, "finished", outcome=outcome)
        return ExecuteReply(id=request.id, outcome=outcome, started=started, ended=time.time())

    async def _progress(self, request: ExecuteRequest, started: float) -> None:
        expected = max(self.info.expected.get(request.call.skill, 0.0), 1e-3)
        while True:
            await asyncio.sleep(PROGRESS_EVERY)
            self._publish(request, "progress", progress=min(0.99, (time.time() - started) / expected))

    def _publish(self, request: ExecuteRequest, phase: Phase, progress: float = 0.0,
                 outcome: Outcome | None = None) -> None:
        event = StepEvent(robot=self.info.robot, id=request.id, call=request.call, phase=phase,
                          progress=1.0 if phase == "finished" else progress, outcome=outcome,
                          time=time.time())
        if self._events is not None:
            self._events.put(event.model_dump_json())

    def _on_cancel(self, sample: Any) -> None:
        request = CancelRequest.model_validate_json(text(sample.payload))
        if self._running is not None and self._running[0] == request.id:
            self._cancelled[request.id] = request.reason
            self._running[1].cancel()
            self._cancels.add(task := asyncio.create_task(self.backend.cancel()))
            task.add_done_callback(self._cancels.discard)


def _json(value: Any) -> str:
    import json

    return json.dumps(value)
