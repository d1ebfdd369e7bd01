"""The planner registry: names mapped to lazy ``module:Class`` targets (``onsite run --planner``).

Each entry is tagged with how its planner uses a language model (``model:required``,
``model:optional`` or ``model:none``), so no caller has to inspect constructors. This module
imports nothing heavy: listing names (``planner_names``, for ``--help``) loads no planner, and a
class is imported only when a planner is made.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal, get_args

from onsite.errors import UsageError
from onsite.registry import Entry, Registry

if TYPE_CHECKING:
    from collections.abc import Callable

    from onsite.language import ChatModel
    from onsite.planning.planners.base import PlannerProtocol

    PlannerClass = Callable[..., PlannerProtocol]

ModelUse = Literal["required", "optional", "none"]

REGISTRY: Registry[PlannerClass] = Registry("planner")
PLANNERS = REGISTRY.entries
"""The registered planners by name (read it; register with ``register_planner``)."""
DEFAULT_PLANNER = "hybrid"
_GIVEN: dict[str, PlannerClass] = {}  # classes registered as objects, not as module:Class


def register_planner(name: str, target: str | PlannerClass, model: ModelUse = "optional",
                     summary: str = "") -> None:
    """Add (or replace) a planner under ``name``: ``target`` is the class or, imported only when
    a planner is made, its ``module:Class``; the class is made with ``seed=`` (and ``model=``,
    unless ``model`` is "none")."""
    if model not in get_args(ModelUse):
        raise UsageError(f"planner {name!r}: model use {model!r} is not one of "
                         f"{', '.join(get_args(ModelUse))}", param="model")
    where = target if isinstance(target, str) else f"{target.__module__}:{target.__qualname__}"
    REGISTRY.register(name, where, summary, {f"model:{model}"})
    _GIVEN.pop(name, None)
    if not isinstance(target, str):
        _GIVEN[name] = target


def unregister_planner(name: str) -> None:
    """Forget a planner (a test's own, say)."""
    PLANNERS.pop(name, None)
    _GIVEN.pop(name, None)


def planner_names() -> list[str]:
    """The registered planners' names, in registration order (nothing is imported)."""
    return REGISTRY.names()


def entry(name: str) -> Entry:
    """The entry of a registered planner; an unknown name says which are known."""
    return REGISTRY.entry(name)


def model_use(name: str) -> ModelUse:
    """How the planner uses a language model; an unknown name says which are known."""
    tags = entry(name).tags
    return next((use for use in get_args(ModelUse) if f"model:{use}" in tags), "optional")


def needs_model(name: str) -> bool:
    """Whether the planner cannot work without a language model."""
    return model_use(name) == "required"


def model_free_planners() -> list[str]:
    """The registered planners that work without a language model (quick to compare)."""
    return [n for n in planner_names() if not needs_model(n)]


def uses_model(name: str) -> bool:
    """Whether the planner can use a language model at all."""
    return model_use(name) != "none"


def make_planner(name: str, *, seed: int = 0, model: ChatModel | None = None) -> PlannerProtocol:
    """Build a registered planner; a model goes to planners that can use one."""
    use = model_use(name)
    if use == "required" and model is None:
        raise UsageError(f"planner {name!r} needs a language model", param="model")
    cls = _GIVEN[name] if name in _GIVEN else REGISTRY.load(name)
    if use == "none" or model is None:
        return cls(seed=seed)
    return cls(seed=seed, model=model)


_HERE = "onsite.planning.planners"
register_planner("grounded", f"{_HERE}.grounded:GroundedPlanner", "optional",
                 "knowledge-grounded allocation; a model only for ambiguous requests")
register_planner("random", f"{_HERE}.grounded:RandomPlanner", "optional",
                 "the paper's random-allocation baseline")
register_planner("optimal", f"{_HERE}.optimal:OptimalPlanner", "optional",
                 "expected-makespan allocation (CP-SAT) and plans that adapt")
register_planner("paper", f"{_HERE}.model:PaperPlanner", "required",
                 "the paper's method: the model decomposes, allocates and plans")
register_planner("commonsense", f"{_HERE}.model:CommonsensePlanner", "required",
                 "the paper's commonsense-allocation baseline")
register_planner("hybrid", f"{_HERE}.model:HybridPlanner", "required",
                 "the model proposes, the robots' knowledge verifies")
