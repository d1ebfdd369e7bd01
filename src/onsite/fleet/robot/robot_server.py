"""A robot as a process: announces itself, answers for its knowledge, executes skill calls.

The robot's knowledge never leaves it except through its answers. One call runs at a time;
progress and the final outcome go out as step events, the outcome also as the query's reply.
Exactly once: a call id runs at most once (asked again, its recorded reply is the answer), a
call for another incarnation is refused, and an incarnation that sees a newer one of its robot
live fences itself (refuses every call and leaves the fleet).
"""

from __future__ import annotations

import asyncio
import json
import logging
import time
from collections import OrderedDict
from typing import Any

from pydantic import ValidationError

from onsite.core.skills import Outcome, OutcomeKind, Skill, SkillCall
from onsite.errors import OnsiteError, UsageError
from onsite.execution.backend import Progress, RobotBackend
from onsite.fleet.wire.protocol import (
    CancelRequest,
    ExecuteReply,
    ExecuteRequest,
    RobotInfo,
    RobotMap,
    RobotStatus,
    alive_key,
    incarnation_of,
    robot_key,
)
from onsite.fleet.wire.responders import problem
from onsite.fleet.wire.session import Bridge, text
from onsite.fleet.wire.step_events import StepPublisher, asked
from onsite.knowledge import RobotKnowledge

log = logging.getLogger(__name__)
KEEP_REPLIES = 1000
"""Replies remembered by call id (a call asked again within them is answered, not re-run)."""


def unreadable(payload: str, err: ValidationError) -> ExecuteReply:
    """The refusal of a request that cannot be read, for the call id it names (if any)."""
    try:
        raw = json.loads(payload)
    except ValueError:
        raw = None
    call_id = raw.get("id") if isinstance(raw, dict) else None
    now = time.time()
    return ExecuteReply(id=call_id if isinstance(call_id, str) else "", started=now, ended=now,
                        outcome=Outcome.failure(f"refused: the request cannot be read "
                                                f"({problem(err)})", kind=OutcomeKind.REFUSED))


class RobotServer:
    """Serves one robot on a fleet: liveliness token, queryables, execution, events."""

    def __init__(self, bridge: Bridge, fleet: str, info: RobotInfo, knowledge: RobotKnowledge,
                 backend: RobotBackend):
        self.bridge, self.fleet, self.info = bridge, fleet, info
        self.knowledge, self.backend = knowledge, backend
        self.incarnation = info.incarnation
        self.calls = 0
        self.reached: str | None = None
        """The place its last navigation reached (None: it has not, or one failed since)."""
        self.fenced = asyncio.Event()
        self._running: tuple[ExecuteRequest, float, asyncio.Task[ExecuteReply]] | None = None
        self._replies: OrderedDict[str, ExecuteReply] = OrderedDict()
        self._cancelled: dict[str, str] = {}
        self._token: Any = None
        self._set_up = False
        self._events = StepPublisher(bridge, robot_key(fleet, info.robot, "events"), info)
        self._cancels: set[asyncio.Task[None]] = set()
        self._static = self._static_answers()

    def key(self, leaf: str) -> str:
        return robot_key(self.fleet, self.info.robot, leaf)

    async def start(self) -> None:
        """Refuse a duplicate id, connect the backend, then declare everything and go live."""
        if await self.bridge.get(alive_key(self.fleet, self.info.robot), liveliness=True, timeout=1.0):
            raise UsageError(f"robot {self.info.robot} is already live on fleet {self.fleet}: stop "
                             "that process or give another robot id", param="robot")
        await self._setup_backend()
        self._events.declare()
        self.bridge.queryable(self.key("*"), self._answer)
        self.bridge.subscribe(self.key("cancel"), self._on_cancel)
        self.bridge.subscribe(alive_key(self.fleet, self.info.robot, "*"), self._on_incarnation,
                              liveliness=True)
        self._token = self.bridge.session.liveliness().declare_token(
            alive_key(self.fleet, self.info.robot, self.incarnation))
        log.info("robot %s live on fleet %s (incarnation %s)", self.info.robot, self.fleet,
                 self.incarnation)

    async def _setup_backend(self) -> None:
        """Connect the backend; its failure, whatever it is, is one OnsiteError line."""
        try:
            await self.backend.setup()
        except OnsiteError:
            raise
        except Exception as err:  # a user's setup can fail in any way (a refused connection...)
            raise OnsiteError(f"robot {self.info.robot}: its backend's setup failed "
                              f"({type(err).__name__}: {err})") from err
        self._set_up = True

    async def stop(self) -> None:
        """Leave the fleet: token first (the coordinator sees it at once), then the backend."""
        if self._token is not None:
            self._token.undeclare()
            self._token = None
        if self._running is not None:
            self._running[2].cancel()
        self.bridge.close()
        if self._set_up:  # a backend whose setup never finished is not closed (it may hang)
            await self.backend.close()

    def _on_incarnation(self, sample: Any) -> None:
        """Two live incarnations of one robot are an alarm: the older fences itself."""
        import zenoh

        other = incarnation_of(str(sample.key_expr))
        if not other or other == self.incarnation or sample.kind != zenoh.SampleKind.PUT:
            return
        log.warning("ALARM: robot %s has two live incarnations (%s here, %s there)",
                    self.info.robot, self.incarnation, other)
        if other > self.incarnation and not self.fenced.is_set():
            log.warning("%s: incarnation %s fenced: a newer one (%s) is live; leaving the fleet",
                        self.info.robot, self.incarnation, other)
            self.fenced.set()
            if self._token is not None:
                self._token.undeclare()
                self._token = None

    def status(self) -> RobotStatus:
        """What the robot is doing now, where it is and what it holds (as its body told; where
        the body does not say, the place its last navigation reached)."""
        body = self.backend.whereabouts()
        running = self._running
        said = asked(self.backend.progress) if running else Progress()
        return RobotStatus(
            robot=self.info.robot, incarnation=self.incarnation, busy=running is not None,
            call=running[0].call if running else None, call_id=running[0].id if running else None,
            since=running[1] if running else None, calls=self.calls,
            room=body.room or self.reached, holding=list(body.held),
            remaining=said.remaining, distance=said.distance)

    def _static_answers(self) -> dict[str, str]:
        """The JSON answer of every queryable leaf that never changes."""
        import json

        i = self.info
        return {
            "info": i.model_dump_json(),
            "knowledge": self.knowledge.model_dump_json(),
            "skills": json.dumps([s.value for s in i.skills]),
            "places": json.dumps(i.places),
            "map": RobotMap(zone=i.zone, rooms=i.rooms).model_dump_json(),
            "start": json.dumps(i.spec.start),
            "gather": json.dumps(i.zone.gather),
        }

    def answers(self) -> dict[str, str]:
        """The JSON answer of every queryable leaf but ``execute``."""
        return {**self._static, "status": self.status().model_dump_json()}

    async def _answer(self, query: Any) -> None:
        leaf = str(query.key_expr).rsplit("/", 1)[-1]
        if leaf == "execute":
            try:
                request = ExecuteRequest.model_validate_json(text(query.payload))
            except ValidationError as err:  # another wire version, or not a request at all
                query.reply(self.key(leaf), unreadable(text(query.payload), err).model_dump_json())
                return
            reply, ran = await self._execute(request)
            query.reply(self.key(leaf), reply.model_dump_json())
            if ran:  # the event after the reply: the coordinator waits for the reply only
                self._events.publish(request.id, request.call, "finished", outcome=reply.outcome)
            return
        answer = (self.status().model_dump_json() if leaf == "status"
                  else self._static.get(leaf))
        if answer is not None:
            query.reply(self.key(leaf), answer)

    async def _execute(self, request: ExecuteRequest) -> tuple[ExecuteReply, bool]:
        """Run a call once (and say whether it ran now): a repeated id gets its reply, a foreign
        incarnation is refused."""
        if request.id in self._replies:
            return self._replies[request.id], False
        if self._running is not None and self._running[0].id == request.id:
            return await asyncio.shield(self._running[2]), False
        refusal = self._refusal(request)
        if refusal is not None:
            now = time.time()
            return ExecuteReply(id=request.id, outcome=refusal, started=now, ended=now), False
        started = time.time()
        task = asyncio.create_task(self._run(request, started, time.monotonic()))
        self._running = (request, started, task)
        self.calls += 1
        try:
            reply = await asyncio.shield(task)
        finally:
            self._running = None
        self._replies[request.id] = reply
        while len(self._replies) > KEEP_REPLIES:
            self._replies.popitem(last=False)
        return reply, True

    def _refusal(self, request: ExecuteRequest) -> Outcome | None:
        """Why this robot will not run the request (None: it will)."""
        if self.fenced.is_set():
            return Outcome.failure(f"fenced: incarnation {self.incarnation} of {self.info.robot} "
                                   "was replaced by a newer one", halted=True, kind=OutcomeKind.FENCED)
        if request.incarnation and request.incarnation != self.incarnation:
            return Outcome.failure(f"refused: call for incarnation {request.incarnation}, this is "
                                   f"{self.incarnation} (the robot restarted)", halted=True,
                                   kind=OutcomeKind.FENCED)
        if self._running is not None:
            return Outcome.failure(f"busy: {self.info.robot} is executing call {self._running[0].id}",
                                   kind=OutcomeKind.BUSY)
        return None

    async def _run(self, request: ExecuteRequest, started: float, since: float) -> ExecuteReply:
        # once the backend's first message is out: the event is off the call's critical path
        asyncio.get_running_loop().call_soon(self._events.publish, request.id, request.call, "started")
        ticker = asyncio.create_task(self._events.tick(request.id, request.call, started,
                                                       self.backend.progress))
        try:
            outcome = await self._backend_call(request.id, request.call, since)
        except asyncio.CancelledError:
            asked = self._cancelled.get(request.id)  # else the robot process is stopping
            outcome = (Outcome.failure(f"cancelled: {asked}", kind=OutcomeKind.CANCELLED)
                       if asked is not None else
                       Outcome.failure("stopped: the robot process is shutting down",
                                       kind=OutcomeKind.STOPPED))
        except Exception as err:  # a backend's bug fails the call, not the robot process
            log.warning("%s: backend failed on %s: %s", self.info.robot, request.call, err)
            outcome = Outcome.failure(f"backend error: {err}", kind=OutcomeKind.BACKEND_ERROR)
        finally:
            ticker.cancel()
            self._cancelled.pop(request.id, None)
        if request.call.skill is Skill.NAVIGATION:
            self.reached = request.call.argument if outcome.ok else None
        return ExecuteReply(id=request.id, outcome=outcome, started=started, ended=time.time())

    async def _backend_call(self, call_id: str, call: SkillCall, since: float) -> Outcome:
        """The backend's call, with its id and when it arrived (its skill's time runs from
        then): the simulated body keeps call ids; another backend just executes it."""
        return await self.backend.execute_call(call_id, call, since)

    def _on_cancel(self, sample: Any) -> None:
        request = CancelRequest.model_validate_json(text(sample.payload))
        if self._running is not None and self._running[0].id == request.id:
            self._cancelled[request.id] = request.reason
            self._running[2].cancel()
            self._cancels.add(task := asyncio.create_task(self.backend.cancel()))
            task.add_done_callback(self._cancels.discard)
