"""What a run's trace says beyond its steps: objects lost in transit by halted robots."""

from __future__ import annotations

from onsite.core.skills import Skill, Status
from onsite.execution.trace import RobotTrace
from onsite.pipeline import RunResult


def carried(trace: RobotTrace) -> str | None:
    """The object a robot held at the end of its trace (picked and not placed since)."""
    holding: str | None = None
    for step in trace.steps:
        if step.outcome is Status.SUCCEEDED and step.skill is Skill.PICK:
            holding = step.argument
        elif step.outcome is Status.SUCCEEDED and step.skill is Skill.PLACE:
            holding = None
    return holding


def lost_in_transit(result: RunResult) -> dict[str, str]:
    """``{object: robot}`` for every object a halted robot was carrying."""
    lost: dict[str, str] = {}
    for robot, trace in result.robots.items():
        obj = carried(trace) if trace.halted else None
        if obj is not None and obj not in result.delivered:
            lost[obj] = robot
    return lost


def mark_lost_in_transit(result: RunResult) -> RunResult:
    """The result with a note per lost object and its subtask's reason saying so."""
    lost = lost_in_transit(result)
    if not lost:
        return result
    why = {o: f"lost in transit: {r} halted while carrying it ({result.robots[r].halt_reason})"
           for o, r in lost.items()}
    results = [res.model_copy(update={"reason": why[res.object]})
               if res.object in why and res.status != "delivered" else res
               for res in result.results]
    notes = [*result.notes, *(f"{o}: {w}" for o, w in why.items())]
    return result.model_copy(update={"results": results, "notes": notes})
