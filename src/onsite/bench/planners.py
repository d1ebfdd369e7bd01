"""Planners for the benchmarks, by name: the registered ones, each task with its own seed."""

from __future__ import annotations

import inspect
from typing import Any

import numpy as np

import onsite.planning.planners as planners_module
from onsite.errors import UsageError
from onsite.planning.planners import PLANNERS, Planner, make_planner


def registered_planners() -> list[str]:
    """The planners registered now (the language-model ones appear once they are)."""
    return list(PLANNERS)


def parse_planners(spec: str | None) -> list[str]:
    """A comma-separated planner list (default: every registered planner), checked by name."""
    names = [n.strip() for n in (spec or "").split(",") if n.strip()] or registered_planners()
    unknown = [n for n in names if n not in PLANNERS]
    if unknown:
        raise UsageError(f"unknown planner(s) {', '.join(unknown)}: use a comma-separated list of "
                         f"{', '.join(PLANNERS)}")
    return list(dict.fromkeys(names))


def needs_model(name: str) -> bool:
    """Whether the planner cannot work without a language model."""
    declared = getattr(planners_module, "MODEL_PLANNERS", None)
    if declared is not None:
        return name in declared
    try:
        param = inspect.signature(PLANNERS[name]).parameters.get("model")
    except (TypeError, ValueError):
        return False
    return param is not None and param.default is inspect.Parameter.empty


def takes_model(name: str) -> bool:
    """Whether the planner can use a language model at all (its factory has ``model``)."""
    try:
        return "model" in inspect.signature(PLANNERS[name]).parameters
    except (TypeError, ValueError):
        return needs_model(name)


def task_seed(seed: int, index: int) -> int:
    """A per-task seed derived from the run seed, so a random planner draws afresh per task."""
    return int(np.random.SeedSequence([seed, index]).generate_state(1)[0] % 2**31)


def build_planner(name: str, seed: int, model: Any = None, *, optional_model: bool = False) -> Planner:
    """Make a registered planner. A model goes to planners that need one, and with
    ``optional_model`` also to those that can use one."""
    if needs_model(name) and model is None:
        raise UsageError(f"planner {name!r} needs a language model: give --model SPEC")
    if model is not None and (needs_model(name) or (optional_model and takes_model(name))):
        return make_planner(name, seed=seed, model=model)
    return make_planner(name, seed=seed)


def usage_of(planner: Planner) -> dict[str, int]:
    """The planner's language-model usage so far (calls and tokens)."""
    usage = planner.llm_usage()
    return {k: int(usage.get(k, 0)) for k in ("calls", "prompt_tokens", "completion_tokens")}


def usage_delta(before: dict[str, int], after: dict[str, int]) -> dict[str, int]:
    """What one task cost (usage counters may be shared by all tasks of one model)."""
    return {k: after[k] - before.get(k, 0) for k in after}
