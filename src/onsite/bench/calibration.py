"""Are the planners' estimates true? Predicted success and time against what the runs did.

Each assignment of a run predicts P(success) (``Assignment.success_probability``) and expected
seconds (priced with the robot's reported failure rates and retries, ``CostModel(reported=True)``,
not the planner's nominal ranking cost); the run says whether its object was delivered and how
long the robots took. The calibration error is the binned expected calibration error (ECE):
over equal-width bins of predicted P, the mean |predicted - observed| weighted by the bin's
share of assignments.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from onsite.context import PlanningContext
from onsite.core.documents import JsonObject
from onsite.planning.allocate.cost import CostModel, estimate, start_offset
from onsite.planning.types import Allocation, Subtask

BINS = 10
REPORTED = CostModel(reported=True)  # expected seconds from the robots' reported failure rates


def expected_calibration_error(predicted: Sequence[float], observed: Sequence[bool],
                               bins: int = BINS) -> float:
    """Binned ECE of probabilities ``predicted`` against outcomes ``observed`` (0 is perfect)."""
    if len(predicted) != len(observed):
        raise ValueError(f"{len(predicted)} predictions for {len(observed)} outcomes")
    if not predicted:
        return float("nan")
    p, o = np.asarray(predicted, dtype=float), np.asarray(observed, dtype=float)
    which = np.minimum((p * bins).astype(int), bins - 1)
    gaps = [abs(p[which == b].mean() - o[which == b].mean()) * (which == b).sum()
            for b in range(bins) if (which == b).any()]
    return float(sum(gaps) / len(p))


def predicted_success(subtasks: list[Subtask], alloc: Allocation) -> list[float]:
    """P(success) per subtask as allocated (0 for a subtask no robot took)."""
    return [(a.success_probability or 0.0) if (a := alloc.get(st.id)) else 0.0 for st in subtasks]


def predicted_makespan(subtasks: list[Subtask], alloc: Allocation, ctx: PlanningContext,
                       model: CostModel = REPORTED) -> float:
    """The allocation's expected makespan (s, the run's clock): each robot's trip from its start
    to its gather room plus its subtasks' expected seconds, priced with what the robot reports
    (``REPORTED``); the latest robot's."""
    load: dict[str, float] = {}
    for st in subtasks:
        a = alloc.get(st.id)
        if a is None or a.robot not in ctx.robots:
            continue
        view = ctx.robots[a.robot]
        start = load.get(a.robot, start_offset(view, model))
        load[a.robot] = start + estimate(view, st.object, model).cost
    return round(max(load.values(), default=0.0), 3)


def calibration(records: Sequence[Any]) -> dict[str, JsonObject]:
    """Per planner: assignments, mean predicted P vs observed rate, ECE; predicted vs observed
    makespan over the tasks it completed (records carry ``planner``, ``predicted``,
    ``observed``, ``predicted_makespan``, ``makespan`` and ``success``)."""
    out: dict[str, JsonObject] = {}
    for name in dict.fromkeys(r.planner for r in records):
        rs = [r for r in records if r.planner == name]
        p = [x for r in rs for x in r.predicted]
        o = [x for r in rs for x in r.observed]
        done = [r for r in rs if r.success]
        out[name] = {
            "planner": name, "assignments": len(p),
            "predicted_success": float(np.mean(p)) if p else None,
            "observed_success": float(np.mean(o)) if o else None,
            "ece": expected_calibration_error(p, o) if p else None,
            "completed": len(done), "tasks": len(rs),
            "predicted_makespan": float(np.mean([r.predicted_makespan for r in done])) if done else None,
            "observed_makespan": float(np.mean([r.makespan for r in done])) if done else None,
        }
    return out


def calibration_lines(cal: dict[str, JsonObject]) -> list[str]:
    """One line per planner: predicted vs observed success (and ECE), predicted vs observed time."""
    def num(v: float | None, fmt: str) -> str:
        return "-" if v is None else format(v, fmt)

    return [f"{c['planner']}: P(success) predicted {num(c['predicted_success'], '.3f')} vs "
            f"observed {num(c['observed_success'], '.3f')} over {c['assignments']} assignments, "
            f"calibration error (ECE, {BINS} bins) {num(c['ece'], '.3f')}; makespan predicted "
            f"{num(c['predicted_makespan'], '.1f')} s vs observed {num(c['observed_makespan'], '.1f')} s "
            f"(simulated seconds, the {c['completed']} of {c['tasks']} tasks completed)"
            for c in cal.values()]
