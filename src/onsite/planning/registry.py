"""The planner registry: names mapped to lazy ``module:Class`` entries (``onsite run --planner``).

Each entry says whether its planner needs a language model, can use one, or never does, so no
caller has to inspect constructors. Classes are imported only when a planner is made.
"""

from __future__ import annotations

import difflib
from dataclasses import dataclass
from importlib import import_module
from typing import Literal

from onsite.errors import UsageError
from onsite.language import ChatModel
from onsite.planning.planners import Planner

ModelUse = Literal["required", "optional", "none"]


@dataclass(frozen=True)
class PlannerEntry:
    """A registered planner: where its class lives and how it uses a language model."""

    target: str
    model: ModelUse
    summary: str = ""


PLANNERS: dict[str, PlannerEntry] = {
    "grounded": PlannerEntry("onsite.planning.planners:GroundedPlanner", "optional",
                             "knowledge-grounded allocation; a model only for ambiguous requests"),
    "random": PlannerEntry("onsite.planning.planners:RandomPlanner", "optional",
                           "the paper's random-allocation baseline"),
    "optimal": PlannerEntry("onsite.planning.optimize_planner:OptimalPlanner", "optional",
                            "expected-makespan allocation (CP-SAT) and plans that adapt"),
    "paper": PlannerEntry("onsite.planning.llm_planners:PaperPlanner", "required",
                          "the paper's method: the model decomposes, allocates and plans"),
    "commonsense": PlannerEntry("onsite.planning.llm_planners:CommonsensePlanner", "required",
                                "the paper's commonsense-allocation baseline"),
    "hybrid": PlannerEntry("onsite.planning.llm_planners:HybridPlanner", "required",
                           "the model proposes, the robots' knowledge verifies"),
}
DEFAULT_PLANNER = "hybrid"


def register_planner(name: str, target: str, model: ModelUse, summary: str = "") -> None:
    """Add (or replace) a planner under ``name``; ``target`` is ``module:Class``."""
    if ":" not in target:
        raise UsageError(f"planner target {target!r}: write it as module:Class")
    PLANNERS[name] = PlannerEntry(target, model, summary)


def entry(name: str) -> PlannerEntry:
    """The entry of a registered planner; an unknown name says which are known."""
    if name not in PLANNERS:
        close = difflib.get_close_matches(name, list(PLANNERS), n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        raise UsageError(f"unknown planner {name!r}{hint}: use one of {', '.join(PLANNERS)}")
    return PLANNERS[name]


def needs_model(name: str) -> bool:
    """Whether the planner cannot work without a language model."""
    return entry(name).model == "required"


def uses_model(name: str) -> bool:
    """Whether the planner can use a language model at all."""
    return entry(name).model != "none"


def make_planner(name: str, *, seed: int = 0, model: ChatModel | None = None) -> Planner:
    """Build a registered planner; a model goes to planners that can use one."""
    found = entry(name)
    if found.model == "required" and model is None:
        raise UsageError(f"planner {name!r} needs a language model: give --model SPEC")
    module, _, cls_name = found.target.partition(":")
    try:
        cls = getattr(import_module(module), cls_name)
    except (ImportError, AttributeError) as err:
        raise UsageError(f"planner {name!r}: cannot import {found.target} ({err})") from err
    if found.model == "none" or model is None:
        return cls(seed=seed)  # type: ignore[no-any-return]
    return cls(seed=seed, model=model)  # type: ignore[no-any-return]
