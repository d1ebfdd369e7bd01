"""Planners for the benchmarks, by name: the registered ones, each task with its own seed."""

from __future__ import annotations

from typing import Any

import numpy as np

from onsite.errors import UsageError
from onsite.language.types import USAGE_KEYS
from onsite.planning.planners.base import PlannerProtocol as Planner
from onsite.planning.planners.registry import (
    PLANNERS,
    entry,
    make_planner,
    model_free_planners,
    needs_model,
    uses_model,
)

__all__ = ["build_planner", "model_free_planners", "needs_model", "parse_planners",
           "registered_planners", "task_seed", "usage_delta", "usage_of", "uses_model"]


def registered_planners() -> list[str]:
    """The registered planners' names."""
    return list(PLANNERS)


def parse_planners(spec: str | None, default: list[str] | None = None) -> list[str]:
    """A comma-separated planner list (default: ``default``, else every registered planner),
    checked by name."""
    if spec is None:
        return registered_planners() if default is None else list(default)
    names = [n.strip() for n in spec.split(",") if n.strip()]
    if not names:
        raise UsageError(f"{spec!r} names no planner: give a comma-separated list of "
                         f"{', '.join(PLANNERS)}", param="planners")
    for n in names:
        entry(n)
    return list(dict.fromkeys(names))


def task_seed(seed: int, index: int) -> int:
    """A per-task seed derived from the run seed, so a random planner draws afresh per task."""
    return int(np.random.SeedSequence([seed, index]).generate_state(1)[0] % 2**31)


def build_planner(name: str, seed: int, model: Any = None, *, optional_model: bool = False) -> Planner:
    """Make a registered planner. A model goes to planners that need one, and with
    ``optional_model`` also to those that can use one."""
    if needs_model(name) and model is None:
        raise UsageError(f"planner {name!r} needs a language model: name one (local, openai:MODEL, ...)",
                         param="model")
    if model is not None and (needs_model(name) or (optional_model and uses_model(name))):
        return make_planner(name, seed=seed, model=model)
    return make_planner(name, seed=seed)


def usage_of(planner: Planner) -> dict[str, int]:
    """The planner's language-model usage so far (calls, cached and failed calls, tokens)."""
    usage = planner.llm_usage()
    return {k: int(usage.get(k, 0)) for k in USAGE_KEYS}


def usage_delta(before: dict[str, int], after: dict[str, int]) -> dict[str, int]:
    """What one task cost (usage counters may be shared by all tasks of one model)."""
    return {k: after[k] - before.get(k, 0) for k in after}
