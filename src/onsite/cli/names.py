"""The library's names the command line shows: planners, defaults, fault forms.

One function per name, each importing the library module that owns the name only when called
(when a command runs, or when its help is shown), so ``onsite --help`` stays fast and the help
texts cannot drift from the library. Help texts name them as ``${planners}`` and the like
(``HELP_NAMES``, filled in by ``fill_help``); options take the defaults through
``default_factory``, called when the command runs or shows its help.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from typing import TypeGuard


def planner_names() -> list[str]:
    """The registered planners, in registration order."""
    from onsite.planning.planners.registry import planner_names

    return planner_names()


def default_planner() -> str:
    """The planner ``onsite run`` and ``bench exp2`` use when none is named."""
    from onsite.planning.planners.registry import DEFAULT_PLANNER

    return DEFAULT_PLANNER


def model_free_planners() -> str:
    """The planners that need no language model, comma-separated (``bench exp1``'s default)."""
    from onsite.planning.planners.registry import model_free_planners

    return ",".join(model_free_planners())


def fault_forms() -> str:
    """The fault forms ``--fault`` takes."""
    from onsite.sim.faults import FAULT_FORMS

    return FAULT_FORMS


def default_knowledge() -> str:
    """The knowledge set used when none is named."""
    from onsite.knowledge_sets import DEFAULT_KNOWLEDGE

    return DEFAULT_KNOWLEDGE


def default_scenario() -> str:
    """The built-in scenario used when none is named."""
    from onsite.scenario import DEFAULT_SCENARIO

    return DEFAULT_SCENARIO


def exp2_scenario() -> str:
    """Experiment 2's scenario (the RoboCup-style arena)."""
    from onsite.bench.exp2 import EXP2_SCENARIO

    return EXP2_SCENARIO


def exp2_instruction() -> str:
    """Experiment 2's instruction."""
    from onsite.bench.exp2 import EXP2_INSTRUCTION

    return EXP2_INSTRUCTION


HELP_NAMES: dict[str, Callable[[], str]] = {
    "planners": lambda: ", ".join(planner_names()),
    "faults": fault_forms,
    "model_free_planners": model_free_planners,
}
_NAME = re.compile(r"\$\{(\w+)\}")


def fill_help(text: str) -> str:
    """A help text with each ``${name}`` of ``HELP_NAMES`` replaced by the library's value."""
    return _NAME.sub(lambda m: HELP_NAMES[m[1]]() if m[1] in HELP_NAMES else m[0], text)


def is_default_factory(value: object) -> TypeGuard[Callable[[], object]]:
    """Whether an option's default is one of these functions (called when help is shown)."""
    return callable(value) and getattr(value, "__module__", None) == __name__
