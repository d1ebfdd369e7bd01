"""Allocation: grounded in every robot's knowledge, or the paper's random baseline."""

from __future__ import annotations

import numpy as np

from onsite.context import PlanningContext, RobotView
from onsite.planning.types import Allocation, Assignment, Subtask


def knowledge_score(view: RobotView, obj: str) -> tuple[float, float] | None:
    """(marginal, best place probability) of ``obj`` for one robot; None if never seen."""
    presence = view.knowledge.objects.get(obj)
    if presence is None:
        return None
    return presence.marginal, max(presence.presence.values())


def _describe(view: RobotView, obj: str) -> str:
    ranked = view.knowledge.ranked_places(obj)
    if not ranked:
        return f"{view.id} has not seen it"
    marginal = view.knowledge.objects[obj].marginal
    place, p = ranked[0]
    return f"{view.id}: marginal {marginal:.3f}, most likely in {place} ({p:.3f})"


def allocate_grounded(subtasks: list[Subtask], ctx: PlanningContext) -> Allocation:
    """Give each subtask to the robot whose knowledge makes success most likely.

    Key: the object's marginal, then its best place probability, then the lighter load.
    An object no robot has seen goes to the least-loaded robot that can act (``unknown``).
    """
    robots = ctx.active()
    load = dict.fromkeys(robots, 0)
    out: Allocation = {}
    if not robots:
        return out
    for st in subtasks:
        scored = {r: s for r, v in robots.items() if (s := knowledge_score(v, st.object))}
        details = "; ".join(_describe(v, st.object) for v in robots.values())
        if scored:
            best = max(scored, key=lambda r: (*scored[r], -load[r]))
            reason = f"highest presence for {st.object} ({details})"
            out[st.id] = Assignment(robot=best, reason=reason,
                                    scores={r: s[0] for r, s in scored.items()})
        else:
            best = min(robots, key=lambda r: load[r])
            reason = f"no robot has seen {st.object}: least-loaded robot that can act"
            out[st.id] = Assignment(robot=best, reason=reason, unknown=True)
        load[best] += 1
    return out


def allocate_random(subtasks: list[Subtask], ctx: PlanningContext, seed: int) -> Allocation:
    """The paper's lower bound: a balanced, seeded random assignment that ignores knowledge."""
    robots = sorted(ctx.active())
    if not robots:
        return {}
    rng = np.random.default_rng(seed)
    start = int(rng.integers(len(robots)))
    pool = [robots[(start + i) % len(robots)] for i in range(len(subtasks))]
    order = rng.permutation(len(pool))
    return {
        st.id: Assignment(robot=pool[j], reason=f"random (balanced, seed {seed})")
        for st, j in zip(subtasks, order, strict=True)
    }
