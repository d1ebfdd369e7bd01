"""What a run's trace cannot say alone: the fate of each object a halted robot was working on.

After a lost call the coordinator asks before it decides: the robot itself if it is back (what
it holds), else the simulated world's state (where the object is), else the robot's own trace
(what it picked and did not place). Each object ends "delivered", "lost in transit" (held by a
halted robot) or "still in its room"; the result's notes say which, and from whom it was learnt.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from onsite.core.tasks import SubtaskStatus
from onsite.fleet.wire.protocol import RobotStatus, WorldState
from onsite.runs import Fate, ObjectFate, RunResult
from onsite.runs.runner import carried, with_fates

CARRIED = "carried by "
"""How the simulated world names an object a robot carries (``carried by R``)."""


def holder_in(where: str) -> str | None:
    """The robot a world location names as carrying the object (None: a room)."""
    return where.removeprefix(CARRIED) if where.startswith(CARRIED) else None


@dataclass
class Facts:
    """What the coordinator could learn after the run: robots back, and the world's state."""

    robots: dict[str, RobotStatus] = field(default_factory=dict)
    world: WorldState | None = None


def fate_of(obj: str, robot: str, result: RunResult, facts: Facts) -> ObjectFate:
    """The fate of ``obj``, which halted ``robot`` was working on."""
    why = result.robots[robot].halt_reason
    back = facts.robots.get(robot)
    if back is not None and obj in back.holding:
        return ObjectFate(object=obj, fate=Fate.HELD, holder=robot, source=robot,
                          detail=f"{robot} is back and holds it")
    if facts.world is not None and obj in facts.world.location:
        where = facts.world.location[obj]
        if (holder := holder_in(where)) is not None:
            return ObjectFate(object=obj, fate=Fate.HELD, holder=holder, source="the world",
                              detail=f"{holder} halted while carrying it ({why})")
        if obj in facts.world.delivered:
            return ObjectFate(object=obj, fate=Fate.DELIVERED, source="the world",
                              detail=f"in {where} (its place completed; {why})")
        return ObjectFate(object=obj, fate=Fate.IN_ROOM, source="the world", detail=f"in {where}")
    if carried(result.robots[robot]) == obj:
        return ObjectFate(object=obj, fate=Fate.HELD, holder=robot, source=f"{robot}'s own trace",
                          detail=f"{robot} halted while carrying it ({why})")
    return ObjectFate(object=obj, fate=Fate.IN_ROOM, source=f"{robot}'s own trace",
                      detail="never picked")


def fates(result: RunResult, facts: Facts) -> list[ObjectFate]:
    """The fate of every undelivered object a halted robot was working on (also one handed over
    to another robot since) or carrying."""
    out: dict[str, ObjectFate] = {}
    undelivered = {r.object for r in result.results if r.status is not SubtaskStatus.DELIVERED}
    for robot in result.halted:
        handed = [m.object for m in result.reallocations if m.from_robot == robot]
        objects = [o for o in [*(r.object for r in result.results if r.robot == robot), *handed]
                   if o in undelivered]
        held = carried(result.robots[robot])
        for obj in [*objects, *([held] if held and held not in result.delivered else [])]:
            if obj not in out:
                out[obj] = fate_of(obj, robot, result, facts)
    return list(out.values())


def reconcile(result: RunResult, facts: Facts) -> RunResult:
    """The result with each halted robot's objects' fates as asked: fates, notes, reasons, and
    the ones delivered after all."""
    found = {f.object: f for f in fates(result, facts)}
    if not found:
        return result
    results = []
    for res in result.results:
        f = found.get(res.object)
        if f is None or res.status is SubtaskStatus.DELIVERED:
            results.append(res)
            continue
        status = SubtaskStatus.DELIVERED if f.fate is Fate.DELIVERED else res.status
        results.append(res.model_copy(update={"status": status, "reason": f.note()}))
    reconciled = result.model_copy(update={
        "results": results, "notes": [*result.notes, *(f.note() for f in found.values())]})
    return with_fates(reconciled, [found.get(f.object, f) for f in result.fates])


def lost_in_transit(result: RunResult) -> dict[str, str]:
    """``{object: robot}`` for every object a halted robot was carrying (from the traces)."""
    return {f.object: f.holder for f in fates(result, Facts())
            if f.fate is Fate.HELD and f.holder is not None}


def mark_lost_in_transit(result: RunResult) -> RunResult:
    """The result reconciled from the traces alone (no robot back, no world to ask)."""
    return reconcile(result, Facts())
