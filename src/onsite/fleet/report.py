"""What a run's trace cannot say alone: the fate of each object a halted robot was working on.

After a lost call the coordinator asks before it decides: the robot itself if it is back (what
it holds), else the simulated world's state (where the object is), else the robot's own trace
(what it picked and did not place). Each object ends "delivered", "lost in transit" (held by a
halted robot) or "still in its room"; the result's notes say which, and from whom it was learnt.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from onsite.core.skills import Skill, Status
from onsite.core.tasks import SubtaskStatus
from onsite.execution.trace import RobotTrace
from onsite.fleet.protocol import RobotStatus, WorldState
from onsite.pipeline import RunResult

CARRIED = "carried by "


def carried(trace: RobotTrace) -> str | None:
    """The object a robot held at the end of its trace (picked and not placed since)."""
    holding: str | None = None
    for step in trace.steps:
        if step.outcome is Status.SUCCEEDED and step.skill is Skill.PICK:
            holding = step.argument
        elif step.outcome is Status.SUCCEEDED and step.skill is Skill.PLACE:
            holding = None
    return holding


@dataclass
class Facts:
    """What the coordinator could learn after the run: robots back, and the world's state."""

    robots: dict[str, RobotStatus] = field(default_factory=dict)
    world: WorldState | None = None


@dataclass(frozen=True)
class Fate:
    """One object's end: ``delivered``, ``lost in transit`` or ``still in its room``."""

    object: str
    fate: str
    robot: str
    detail: str
    source: str

    def note(self) -> str:
        return f"{self.object}: {self.fate}: {self.detail}; learnt from {self.source}"


def fate_of(obj: str, robot: str, result: RunResult, facts: Facts) -> Fate:
    """The fate of ``obj``, which halted ``robot`` was working on."""
    why = result.robots[robot].halt_reason
    back = facts.robots.get(robot)
    if back is not None and obj in back.holding:
        return Fate(obj, "lost in transit", robot, f"{robot} is back and holds it", robot)
    if facts.world is not None and obj in facts.world.location:
        where = facts.world.location[obj]
        if where.startswith(CARRIED):
            holder = where.removeprefix(CARRIED)
            return Fate(obj, "lost in transit", robot,
                        f"{holder} halted while carrying it ({why})", "the world")
        if obj in facts.world.delivered:
            return Fate(obj, "delivered", robot, f"in {where} (its place completed; {why})",
                        "the world")
        return Fate(obj, "still in its room", robot, f"in {where}", "the world")
    if carried(result.robots[robot]) == obj:
        return Fate(obj, "lost in transit", robot, f"{robot} halted while carrying it ({why})",
                    f"{robot}'s own trace")
    return Fate(obj, "still in its room", robot, "never picked", f"{robot}'s own trace")


def fates(result: RunResult, facts: Facts) -> list[Fate]:
    """The fate of every undelivered object a halted robot was working on (also one handed over
    to another robot since) or carrying."""
    out: dict[str, Fate] = {}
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
    """The result with each halted robot's objects' fates: notes, reasons, and delivered ones."""
    found = {f.object: f for f in fates(result, facts)}
    if not found:
        return result
    results = []
    for res in result.results:
        f = found.get(res.object)
        if f is None or res.status is SubtaskStatus.DELIVERED:
            results.append(res)
            continue
        status = SubtaskStatus.DELIVERED if f.fate == "delivered" else res.status
        results.append(res.model_copy(update={"status": status, "reason": f.note()}))
    delivered = [r.object for r in results if r.status is SubtaskStatus.DELIVERED]
    wanted = [st.object for st in result.subtasks]
    return result.model_copy(update={
        "results": results, "notes": [*result.notes, *(f.note() for f in found.values())],
        "delivered": [o for o in wanted if o in delivered],
        "undelivered": [o for o in wanted if o not in delivered],
        "success": bool(wanted) and all(o in delivered for o in wanted)})


def lost_in_transit(result: RunResult) -> dict[str, str]:
    """``{object: robot}`` for every object a halted robot was carrying (from the traces)."""
    return {f.object: f.robot for f in fates(result, Facts()) if f.fate == "lost in transit"}


def mark_lost_in_transit(result: RunResult) -> RunResult:
    """The result reconciled from the traces alone (no robot back, no world to ask)."""
    return reconcile(result, Facts())
