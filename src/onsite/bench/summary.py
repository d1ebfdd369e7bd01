"""Summaries over tasks and repeats: success counts per type, rates, means with 95% CIs."""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from scipy import stats

from onsite.bench.score import TaskScore
from onsite.bench.tasks import type_order
from onsite.core.documents import JsonObject


def mean_ci(values: Sequence[float]) -> tuple[float, float | None]:
    """Mean and the half-width of its 95% Student-t interval (None for fewer than two values)."""
    if not values:
        return math.nan, None
    arr = np.asarray(values, dtype=float)
    if len(arr) < 2:
        return float(arr.mean()), None
    sem = float(arr.std(ddof=1)) / math.sqrt(len(arr))
    return float(arr.mean()), float(stats.t.ppf(0.975, len(arr) - 1) * sem)


def wilson(successes: int, n: int) -> tuple[float, float]:
    """The 95% Wilson interval of a success rate (0, 1 for no trials)."""
    if n <= 0:
        return 0.0, 1.0
    ci = stats.binomtest(successes, n).proportion_ci(0.95, method="wilson")
    return float(ci.low), float(ci.high)


def ordered_types(scores: Sequence[TaskScore]) -> list[str]:
    """The paper's types first, then any other types found in the tasks."""
    return type_order(s.type for s in scores)


def counts(scores: Sequence[TaskScore]) -> list[int]:
    """[successes, tasks]."""
    return [sum(s.success for s in scores), len(scores)]


def summarize(scores: list[TaskScore], planners: list[str], seeds: list[int]) -> dict[str, JsonObject]:
    """The ``summary`` of ``--json``: one entry per planner."""
    return {p: summarize_planner([s for s in scores if s.planner == p], seeds) for p in planners}


def summarize_planner(scores: list[TaskScore], seeds: list[int]) -> JsonObject:
    """Counts per type and in total (summed over repeats), rates, costs and the 95% CIs."""
    types = ordered_types(scores)
    n = max(len(scores), 1)
    targets = sum(len(s.objects) for s in scores)
    return {
        "by_type": {t: counts([s for s in scores if s.type == t]) for t in types},
        "total": counts(scores),
        "subtask_accuracy": sum(s.correct_subtasks for s in scores) / max(targets, 1),
        "decomposition_exact": sum(s.decomposition_exact for s in scores) / n,
        "llm_calls_per_task": sum(s.llm.get("calls", 0) for s in scores) / n,
        "cached_calls_per_task": sum(s.llm.get("cached_calls", 0) for s in scores) / n,
        "prompt_tokens_per_task": sum(s.llm.get("prompt_tokens", 0) for s in scores) / n,
        "seconds_per_task": sum(s.seconds for s in scores) / n,
        "repeats": len(seeds),
        "ci95": _per_seed_ci(scores, types, seeds),
    }


def _per_seed_ci(scores: list[TaskScore], types: list[str], seeds: list[int]) -> JsonObject:
    """Per type and total: successes per task set, as [mean, 95% half-width or None]."""
    out: JsonObject = {}
    for t in [*types, "total"]:
        per_seed = [sum(s.success for s in scores if s.seed == seed and t in ("total", s.type))
                    for seed in seeds]
        mean, half = mean_ci(per_seed)
        out[t] = [round(mean, 4), None if half is None else round(half, 4)]
    return out
