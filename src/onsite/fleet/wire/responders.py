"""One robot id, one responder: the coordinator's checks on the replies to one skill call.

Without a secure fleet (``secure``), any process on the network can declare a queryable on a
robot's ``execute`` key and answer its calls. So every reply to a call is gathered until the
query ends (Zenoh ends it once every responder has finished), and:

- a second reply (two responders for one robot id) is an alarm, not a result: the call fails,
  the robot halts, and one ``ALARM`` line names both answers;
- a refusal for another incarnation (an older process fencing itself) is not a second
  responder, it is the exactly-once protocol at work;
- a reply that does not parse as an ``ExecuteReply`` for this call id is a faulty robot: one
  line, the call fails, never a traceback.
"""

from __future__ import annotations

import asyncio
import logging
import time
from collections.abc import Callable
from typing import Any

from pydantic import ValidationError

from onsite.core.documents import JsonObject
from onsite.core.skills import Outcome, OutcomeKind
from onsite.errors import first_problem
from onsite.fleet.wire.protocol import ExecuteReply, robot_of
from onsite.fleet.wire.session import Bridge, is_name, text
from onsite.limits import one_line

log = logging.getLogger(__name__)
MAX_SHOWN = 120


def _short(answer: str) -> str:
    flat = " ".join(answer.split())
    return flat if len(flat) <= MAX_SHOWN else flat[:MAX_SHOWN] + "..."


def failed_reply(call_id: str, reason: str) -> ExecuteReply:
    """A failed, halted reply standing in for an answer that cannot be trusted."""
    now = time.time()
    return ExecuteReply(id=call_id, outcome=Outcome.failure(reason, halted=True,
                                                            kind=OutcomeKind.UNTRUSTED),
                        started=now, ended=now)


def parse_reply(robot: str, call_id: str, answer: str) -> ExecuteReply:
    """The reply checked against the schema and the call id; a bad one is a failed call (one line)."""
    try:
        reply = ExecuteReply.model_validate_json(answer)
    except ValidationError as err:
        reason = f"malformed reply from {robot} ({problem(err)}): {_short(answer)}"
        log.warning("%s; the robot is treated as faulty", reason)
        return failed_reply(call_id, reason)
    if call_id and reply.id != call_id:
        reason = f"reply from {robot} for another call ({_short(reply.id)}, not {call_id})"
        log.warning("%s; the robot is treated as faulty", reason)
        return failed_reply(call_id, reason)
    return reply


def foreign_cancel(robot: str, call_id: str, outcome: Outcome, asked: set[str]) -> Outcome:
    """A call cancelled though this coordinator never asked (anyone can send a cancel to an open
    fleet) is an alarm: one line, and the outcome's reason says so."""
    reason = outcome.reason or ""
    if outcome.kind is not OutcomeKind.CANCELLED or call_id in asked:
        return outcome
    alarm = (f"ALARM: call {call_id} for robot {robot} was cancelled by a process other than this "
             f"coordinator ({_short(reason)})")
    log.warning("%s; use a secure fleet (onsite fleet keys) to rule that out", alarm)
    return outcome.model_copy(update={"reason": alarm, "kind": OutcomeKind.UNTRUSTED})


def _fencing(answer: str) -> bool:
    """Whether ``answer`` is a robot refusing a call meant for another incarnation of it."""
    try:
        kind = ExecuteReply.model_validate_json(answer).outcome.kind
    except ValidationError:
        return False
    return kind is OutcomeKind.FENCED


def judge(robot: str, call_id: str, answers: list[str]) -> str | None:
    """The one answer to trust among the replies to one call: None when there was none; two
    responders (refusals by fenced incarnations aside) give an alarm reply instead."""
    if len(answers) <= 1:
        return answers[0] if answers else None
    real = [a for a in answers if not _fencing(a)]
    if len(real) <= 1:
        return (real or answers)[0]
    reason = (f"ALARM: {len(real)} responders answered call {call_id} for robot {robot} (one robot "
              f"id, one responder): {' | '.join(_short(a) for a in real)}")
    log.warning("%s; no answer is trusted, the robot halts (use a secure fleet: onsite fleet keys)",
                reason)
    return failed_reply(call_id, reason).model_dump_json()


def only_reply(bridge: Bridge, querier: Any, payload: str, robot: str,
               call_id: str) -> asyncio.Future[str | None]:
    """The answer to a query of one robot once the query ends, judged (``judge``); None when the
    query ends unanswered (its robot's session ended or it restarted)."""
    import zenoh

    future: asyncio.Future[str | None] = bridge.loop.create_future()
    answers: list[str] = []

    def on_reply(reply: Any) -> None:  # on Zenoh's thread; every reply comes before on_done
        if reply.ok is not None:
            answers.append(text(reply.ok.payload))

    def settle() -> None:
        if not future.done():
            future.set_result(judge(robot, call_id, answers))

    querier.get(zenoh.handlers.Callback(on_reply, lambda: bridge.call(settle), indirect=False),
                payload=payload)
    return future


def problem(err: ValueError) -> str:
    """What is wrong with a message that does not parse, on one line."""
    if isinstance(err, ValidationError):
        where, what = first_problem(err)
        return one_line(f"{where}: {what}" if where != "top level" else what)
    return one_line(str(err))


def checked_answers(replies: list[tuple[str, str]], parse: Callable[[str], Any]) -> JsonObject:
    """Each robot's parsed answer among ``(key, text)`` replies to a query of every robot; a robot
    whose answer does not parse, or that answered twice (two responders), is left out (one line)."""
    seen: dict[str, list[str]] = {}
    for key, answer in replies:
        robot = robot_of(key)
        if is_name(robot):  # a reply on a wildcard key names no robot
            seen.setdefault(robot, []).append(answer)
    out: JsonObject = {}
    for robot, answers in seen.items():
        if len(answers) > 1:
            log.warning("ALARM: %d responders answered for robot %s (one robot id, one responder): "
                        "left out", len(answers), robot)
            continue
        try:
            out[robot] = parse(answers[0])
        except ValueError as err:  # pydantic's ValidationError is a ValueError
            log.warning("malformed answer from robot %s (%s): left out, treated as faulty", robot,
                        problem(err))
    return out
