"""The coordinator's view of a fleet: who is live, waiting for robots, what each reports."""

from __future__ import annotations

import asyncio
import logging
import time
from collections.abc import Callable
from typing import Any

from pydantic import BaseModel

from onsite.core.documents import JsonObject
from onsite.errors import UsageError
from onsite.fleet.wire.protocol import (
    RobotInfo,
    RobotStatus,
    incarnation_of,
    robot_key,
    robot_of,
    world_key,
)
from onsite.fleet.wire.responders import checked_answers
from onsite.fleet.wire.session import Bridge
from onsite.knowledge import KnowledgeSet, RobotKnowledge
from onsite.site import Site

SETTLE = 0.5
"""Seconds between the two answers that must agree when no robot count is given."""
Wanted = int | list[str] | None
"""How many robots to wait for, or which ids; None: whoever is live (at least one)."""
log = logging.getLogger(__name__)


async def live_robots(bridge: Bridge, fleet: str, timeout: float = 1.0) -> list[str]:
    """Ids of the robots whose liveliness token is up, sorted; two tokens for one id are an alarm."""
    replies = await bridge.get(robot_key(fleet, "*", "alive/**"), liveliness=True, timeout=timeout)
    tokens: dict[str, set[str]] = {}
    for key, _ in replies:
        tokens.setdefault(robot_of(key), set()).add(incarnation_of(key))
    tokens.pop("", None)
    for robot, incs in sorted(tokens.items()):
        if len(incs) > 1:
            log.warning("ALARM: robot %s has %d live liveliness tokens (%s): a restart in progress "
                        "or an impostor; calls go to the newest (a secure fleet rules impostors "
                        "out: onsite fleet keys)", robot, len(incs), ", ".join(sorted(incs)))
    return sorted(tokens)


def _missing(live: list[str], wanted: Wanted) -> list[str] | int:
    """Who is still missing (ids), or how many (a count); empty / 0 when satisfied."""
    if isinstance(wanted, list):
        return [r for r in wanted if r not in live]
    need = 1 if wanted is None else wanted
    return max(need - len(live), 0)


async def wait_for_robots(bridge: Bridge, fleet: str, wanted: Wanted = None,
                          timeout: float = 10.0) -> list[str]:
    """Wait until the wanted robots are live; the message names who is missing on timeout."""
    started = time.monotonic()
    until = started + timeout
    before: list[str] | None = None
    seen: set[str] = set()
    while True:
        live = await live_robots(bridge, fleet)
        seen.update(live)
        log.debug("fleet %s at %.2f s: live %s", fleet, time.monotonic() - started, live or "none")
        missing = _missing(live, wanted)
        if not missing and isinstance(wanted, list):
            return [r for r in live if r in wanted]
        if not missing and (wanted is not None or live == before):
            return live  # with no count given, the same answer twice: nobody is still joining
        if time.monotonic() >= until:
            if not missing:
                return live
            raise UsageError(_missing_message(fleet, sorted(seen), missing, timeout))
        before = live
        await asyncio.sleep(SETTLE if not missing else 0.2)


def _missing_message(fleet: str, live: list[str], missing: list[str] | int, timeout: float) -> str:
    """Who is missing, and who answered in any look of the wait (one look can miss a robot)."""
    who = (f"robot(s) {', '.join(missing)}" if isinstance(missing, list)
           else f"{missing} more robot(s)")
    seen = ", ".join(live) or "none"
    return (f"waited {timeout:g} s on fleet {fleet} for {who}; live during the wait: {seen}; "
            "start them (onsite fleet up, or onsite robot serve for one robot) or check the fleet "
            "name and the endpoint")


async def query_robots(bridge: Bridge, fleet: str, ids: list[str],
                       timeout: float = 5.0) -> dict[str, tuple[RobotInfo, RobotKnowledge]]:
    """Every robot's info and knowledge, asked of all robots at once (one query each)."""
    infos, knowledge = await asyncio.gather(
        _gather(bridge, robot_key(fleet, "*", "info"), RobotInfo.model_validate_json, timeout),
        _gather(bridge, robot_key(fleet, "*", "knowledge"), RobotKnowledge.model_validate_json,
                timeout))
    silent = [r for r in ids if r not in infos or r not in knowledge]
    if len(silent) == len(ids):
        raise UsageError(f"robot(s) {', '.join(silent)} on fleet {fleet} did not answer for their "
                         "info and knowledge; check that they run the same onsite version")
    if silent:  # a token without a robot behind it (a rogue's, or a robot not ready) blocks nobody
        log.warning("robot(s) %s on fleet %s did not answer for their info and knowledge: left "
                    "out of this run", ", ".join(silent), fleet)
    return {r: (infos[r], knowledge[r]) for r in ids if r not in silent}


async def link_directly(bridge: Bridge, fleet: str, timeout: float = 5.0) -> None:
    """On a directly linked fleet, wait until this process links to each robot and the world,
    so no call of the run depends on the router; one line when some are reached only through it."""
    if not bridge.direct:  # through the hub: no link to wait for, no query to ask
        return
    repliers: set[str] = set()
    await asyncio.gather(bridge.get(robot_key(fleet, "*", "status"), repliers=repliers),
                         bridge.get(world_key(fleet, "state"), repliers=repliers))
    if missing := await bridge.linked(repliers, timeout):
        log.warning("fleet %s: %d process(es) reached only through the router", fleet, len(missing))


async def _gather(bridge: Bridge, key: str, parse: Callable[[str], Any],
                  timeout: float) -> JsonObject:
    """Every robot's answer on ``key`` (a robot key with ``*``), checked: a malformed answer or
    two answers for one robot id leave that robot out, with one line."""
    return checked_answers(await bridge.get(key, timeout=timeout), parse)


async def robot_statuses(bridge: Bridge, fleet: str, timeout: float = 2.0) -> dict[str, RobotStatus]:
    """What every live robot is doing now."""
    return await _gather(bridge, robot_key(fleet, "*", "status"), RobotStatus.model_validate_json,
                         timeout)


async def idle_robots(bridge: Bridge, fleet: str, ids: list[str], timeout: float,
                      joined: frozenset[str] = frozenset()) -> dict[str, RobotStatus]:
    """Wait up to ``timeout`` s for the robots of ``ids`` to end the call each runs (another
    run's, or one a coordinator that died left behind: the robot finishes it); those still busy,
    with their statuses. A call of ``joined`` (this run's own, resumed) is no obstacle."""
    until = time.monotonic() + timeout
    while True:
        statuses = await robot_statuses(bridge, fleet)
        busy = {r: s for r, s in statuses.items()
                if r in ids and s.busy and s.call_id not in joined}
        if not busy or time.monotonic() > until:
            return busy
        await asyncio.sleep(0.1)


def busy_note(status: RobotStatus) -> str:
    """Why a robot is left out of a run: the call it is still running."""
    call = f"{status.call.skill} {status.call.argument}" if status.call else "a call"
    return (f"{status.robot}: left out of this run, still running call {status.call_id} "
            f"({call}) of another run")


def fleet_site(reports: dict[str, tuple[RobotInfo, RobotKnowledge]], name: str = "") -> Site:
    """The site as the robots report it: their rooms, zones, specs and known labels, merged."""
    infos = [info for info, _ in reports.values()]
    rooms = {room.id: room for info in infos for room in info.rooms}
    zones = {info.zone.id: info.zone for info in infos}
    labels: dict[str, list[str]] = {}
    for info in infos:
        for label, aliases in info.labels.items():
            labels.setdefault(label, [])
            labels[label] += [a for a in aliases if a not in labels[label]]
    sites = sorted({info.site for info in infos})
    return Site(name=name or "+".join(sites) or "fleet", rooms=rooms, zones=zones,
                robots={info.robot: info.spec for info in infos}, labels=labels)


def fleet_knowledge(reports: dict[str, tuple[RobotInfo, RobotKnowledge]]) -> KnowledgeSet:
    """Each robot's knowledge, exactly as it answered."""
    return {r: k for r, (_, k) in reports.items()}


class RobotRow(BaseModel):
    """One live robot as ``onsite fleet status`` lists it ("-" where the robot does not say)."""

    robot: str
    incarnation: str = "-"
    room: str = "-"
    holding: str = "-"
    skills: list[str]
    places: list[str]
    backend: str
    pid: int
    step: str


def _said(value: Any) -> str:
    """A status field as text: lists joined, nothing said as "-"."""
    if value is None or value == "" or value == []:
        return "-"
    if isinstance(value, list | tuple):
        return ", ".join(str(v) for v in value)
    return str(value)


def _status_fields(status: RobotStatus | None) -> dict[str, str]:
    """Incarnation, room and what the robot holds, as its status says ("-" where it says nothing)."""
    if status is None:
        return dict.fromkeys(("incarnation", "room", "holding"), "-")
    return {"incarnation": _said(status.incarnation), "room": _said(status.room),
            "holding": _said(status.holding)}


def _step(status: RobotStatus | None) -> str:
    """The call in progress, with what the robot says is left of it ("idle" when none)."""
    call = getattr(status, "call", None)
    if status is None or call is None:
        return "idle"
    left = [f"{status.remaining:.0f} s" if status.remaining is not None else "",
            f"{status.distance:.1f} m" if status.distance is not None else ""]
    said = ", ".join(x for x in left if x)
    return f"{call} ({said} left)" if said else str(call)


async def fleet_status(bridge: Bridge, fleet: str) -> list[RobotRow]:
    """Every live robot with its incarnation, room, what it holds, current call, skills and places."""
    ids = await live_robots(bridge, fleet)
    infos = await _gather(bridge, robot_key(fleet, "*", "info"), RobotInfo.model_validate_json, 2.0)
    statuses = await robot_statuses(bridge, fleet)
    rows = []
    for r in ids:
        info, status = infos.get(r), statuses.get(r)
        rows.append(RobotRow(robot=r, skills=[s.value for s in info.skills] if info else [],
                             places=info.places if info else [], backend=info.backend if info else "?",
                             pid=info.pid if info else 0, step=_step(status),
                             **_status_fields(status)))
    return rows
