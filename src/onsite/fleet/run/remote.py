"""A remote robot as a ``RobotBackend``: skill calls over Zenoh, a lost robot detected.

The call's reply is awaited together with the liveliness of the incarnation it was sent to and
the robot's heartbeats (its step events, every ``PROGRESS_EVERY`` s while it runs a call): when
the token drops (the process was killed, hung past its lease, or closed its session) or
``MISSED`` heartbeats in a row do not come (the process hangs), the call fails at once with
``halted=True``. A call past its deadline is cancelled by the executor (``cancel()``).
"""

from __future__ import annotations

import asyncio
import logging
import time
from collections.abc import Callable
from typing import Any

from onsite.core.skills import Outcome, OutcomeKind, SkillCall
from onsite.execution.backend import RobotBackend
from onsite.execution.stop import Stop
from onsite.fleet.wire.protocol import (
    CancelRequest,
    ExecuteReply,
    ExecuteRequest,
    alive_key,
    incarnation_of,
    new_call_id,
    robot_key,
    robot_of,
)
from onsite.fleet.wire.responders import foreign_cancel, only_reply, parse_reply
from onsite.fleet.wire.session import Bridge
from onsite.fleet.wire.step_events import PROGRESS_EVERY

log = logging.getLogger(__name__)
LOST_GRACE = 1.0
"""Seconds an unanswered call waits for the robot's liveliness to confirm it is gone."""
MISSED = 3
"""Heartbeats (progress events) missed in a row that make a running robot count as hung."""
TICK = PROGRESS_EVERY / 5
"""Seconds between checks for silent robots (a stall is seen at most this late)."""
EVENTS_KEPT = 4096
"""Step events Zenoh keeps between two ticks (the newest: a robot heard is never lost)."""
LOST = "robot lost: its liveliness token dropped (process killed, hung or disconnected)"
STALLED = (f"robot stalled: {MISSED} heartbeats missed mid-skill (process hung or cut off)")
CANCEL_WAIT = 5.0
"""Seconds an interrupted run waits for a robot to confirm the cancellation of its call."""
INTERRUPTED = "run interrupted: the call was cancelled"
CallLog = Callable[[str, str, str, SkillCall, Outcome | None], None]
"""Told of each call sent (robot, call id, incarnation, call, None) and of its outcome."""


class Liveliness:
    """Which incarnations of which robots are live, and when each robot was last heard from;
    wakes whoever waits on an incarnation that drops."""

    def __init__(self, bridge: Bridge, fleet: str) -> None:
        import zenoh

        self._put, self._closed = zenoh.SampleKind.PUT, zenoh.ZError
        self.incarnations: dict[str, set[str]] = {}
        self.heard: dict[str, float] = {}
        self._waiters: dict[tuple[str, str], list[asyncio.Future[None]]] = {}
        self._watched: dict[asyncio.Future[None], tuple[str, float]] = {}
        self._ticker: asyncio.TimerHandle | None = None
        self.bridge = bridge
        bridge.subscribe(alive_key(fleet, "*"), self._on_change, liveliness=True)
        # kept by Zenoh, read at each tick: an event costs the coordinator no Python at arrival
        self._events = bridge.session.declare_subscriber(
            robot_key(fleet, "*", "events"), zenoh.handlers.RingChannel(EVENTS_KEPT))

    @property
    def live(self) -> set[str]:
        return {r for r, incs in self.incarnations.items() if incs}

    def current(self, robot: str) -> str:
        """The newest live incarnation of ``robot`` ("" when none or an unversioned token)."""
        return max(self.incarnations.get(robot) or {""})

    def _drain(self, now: float) -> None:
        """Every robot with an event since the last tick was heard (at most a tick ago)."""
        try:
            while (sample := self._events.try_recv()) is not None:
                self.heard[robot_of(str(sample.key_expr))] = now
        except self._closed:  # the session closed: no more events
            return

    def _on_change(self, sample: Any) -> None:
        key = str(sample.key_expr)
        robot, inc = robot_of(key), incarnation_of(key)
        incs = self.incarnations.setdefault(robot, set())
        if sample.kind == self._put:
            if incs - {inc}:
                log.warning("ALARM: robot %s has two live incarnations (%s); calls go to the newest,"
                            " the older fences itself", robot, ", ".join(sorted(incs | {inc})))
            incs.add(inc)
            return
        incs.discard(inc)
        log.info("%s lost (liveliness token of incarnation %s dropped)", robot, inc or "-")
        for key_ in [(robot, inc), *([(robot, "")] if not incs else [])]:
            for future in self._waiters.pop(key_, []):
                if not future.done():
                    future.set_result(None)

    def lost(self, robot: str, incarnation: str = "") -> asyncio.Future[None]:
        """A future that completes when that incarnation of ``robot`` drops (at once if it is
        not live); ``""``: when the robot has no live incarnation left."""
        future: asyncio.Future[None] = asyncio.get_running_loop().create_future()
        incs = self.incarnations.get(robot) or set()
        if (incarnation and incarnation not in incs) or not incs:
            future.set_result(None)
        else:
            self._waiters.setdefault((robot, incarnation), []).append(future)
        return future

    def stalled(self, robot: str) -> asyncio.Future[None]:
        """A future that completes when ``robot`` has been silent for ``MISSED`` heartbeats (one
        ticker checks every call in flight)."""
        loop = asyncio.get_running_loop()
        future: asyncio.Future[None] = loop.create_future()
        self._watched[future] = (robot, time.monotonic())
        future.add_done_callback(self._unwatch)
        if self._ticker is None:
            self._ticker = loop.call_later(TICK, self._tick)
        return future

    def _unwatch(self, future: asyncio.Future[None]) -> None:
        self._watched.pop(future, None)

    def _tick(self) -> None:
        self._ticker = None
        if not self._watched:
            return
        now = time.monotonic()
        self._drain(now)
        for future, (robot, since) in list(self._watched.items()):
            silent = now - max(since, self.heard.get(robot, since)) >= MISSED * PROGRESS_EVERY
            if silent and not future.done():  # a cancelled one leaves at the loop's next turn
                future.set_result(None)
        if self._watched:
            self._ticker = asyncio.get_running_loop().call_later(TICK, self._tick)


class RemoteRobotBackend(RobotBackend):
    """Executes skill calls on a robot process of the fleet, each call id at most once."""

    def __init__(self, bridge: Bridge, fleet: str, robot: str, liveliness: Liveliness,
                 timeout: float = 3600.0, call_log: CallLog | None = None,
                 stop: Stop | None = None) -> None:
        self.bridge, self.fleet, self.robot = bridge, fleet, robot
        self.liveliness, self.timeout, self.call_log = liveliness, timeout, call_log
        self.stop = stop or Stop()
        self._current: str | None = None
        # declared before the run: its routes are known by the first call
        self._querier = bridge.querier(robot_key(fleet, robot, "execute"), timeout)
        self.last_reply: ExecuteReply | None = None
        self._cancelled: set[str] = set()  # the calls this coordinator asked to cancel

    async def execute(self, call: SkillCall) -> Outcome:
        return await self.execute_as(new_call_id(), call)

    async def execute_as(self, call_id: str, call: SkillCall) -> Outcome:
        """Send call ``call_id`` to the robot's live incarnation (an id sent before is answered
        from the robot's, or the world's, record: it never runs twice)."""
        if self.stop.is_set():
            return Outcome.failure(INTERRUPTED.split(":")[0], halted=True,
                                   kind=OutcomeKind.INTERRUPTED)
        incarnation = self.liveliness.current(self.robot)
        request = ExecuteRequest(id=call_id, call=call, incarnation=incarnation)
        self._current = request.id
        if self.call_log is not None:
            self.call_log(self.robot, request.id, incarnation, call, None)
        outcome = await self._send(request)  # _current stays: a timed-out call is cancelled after
        if self.call_log is not None:
            self.call_log(self.robot, request.id, incarnation, call, outcome)
        return outcome

    async def _send(self, request: ExecuteRequest) -> Outcome:
        reply = only_reply(self.bridge, self._querier, request.model_dump_json(), self.robot,
                           request.id)
        lost = self.liveliness.lost(self.robot, request.incarnation)
        stalled = self.liveliness.stalled(self.robot)
        try:
            either: list[asyncio.Future[Any]] = [reply, lost, stalled, self.stop.future]
            await asyncio.wait(either, return_when=asyncio.FIRST_COMPLETED)
            if self.stop.is_set() and not reply.done():
                await self._cancel(request.id, "run interrupted")
                pending: list[asyncio.Future[Any]] = [reply, lost]
                await asyncio.wait(pending, timeout=CANCEL_WAIT,
                                   return_when=asyncio.FIRST_COMPLETED)
        finally:
            lost.cancel()
            stalled.cancel()
            answered = reply.done()
            if not answered:
                reply.cancel()
        if not answered:
            if not lost.cancelled() and lost.done():
                return Outcome.failure(LOST, halted=True, kind=OutcomeKind.LOST)
            if self.stop.is_set():
                return Outcome.failure(f"{INTERRUPTED}; the robot did not confirm within "
                                       f"{CANCEL_WAIT:g} s", halted=True,
                                       kind=OutcomeKind.INTERRUPTED)
            await self._cancel(request.id, "heartbeats missed")
            return Outcome.failure(STALLED, halted=True, kind=OutcomeKind.STALLED)
        answer = reply.result()
        if answer is None:  # the query ended unanswered: its robot's session ended or it restarted
            gone = self.liveliness.lost(self.robot, request.incarnation)
            await asyncio.wait([gone], timeout=LOST_GRACE)
            confirmed = gone.done()
            gone.cancel()
            return Outcome.failure(LOST if confirmed else "no answer from the robot", halted=True,
                                   kind=OutcomeKind.LOST)
        self.last_reply = parse_reply(self.robot, request.id, answer)
        outcome = foreign_cancel(self.robot, request.id, self.last_reply.outcome, self._cancelled)
        if outcome.kind == OutcomeKind.BUSY:  # another run's call: this robot is not this run's now
            return outcome.model_copy(update={"halted": True,
                                              "reason": f"{outcome.reason} of another run"})
        if self.stop.is_set() and not outcome.halted:  # the run ends here for this robot
            return outcome.model_copy(update={"halted": True, "reason": outcome.reason or INTERRUPTED})
        return outcome

    async def cancel(self) -> None:
        """Ask the robot to abort the call in progress (it may be hung and never hear it); a
        stopped run's calls are cancelled as the stop is seen, with that reason."""
        if self._current is not None and not self.stop.is_set():
            await self._cancel(self._current, "deadline passed")

    async def _cancel(self, call_id: str, reason: str) -> None:
        message = CancelRequest(id=call_id, reason=reason)
        self._cancelled.add(call_id)
        self.bridge.session.put(robot_key(self.fleet, self.robot, "cancel"), message.model_dump_json())
