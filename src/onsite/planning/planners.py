"""Planners: one object per method, chosen by name (``onsite run --planner NAME``).

A planner decomposes an instruction, allocates the subtasks and makes each robot's
sequencer. The language-model planners (paper, commonsense, hybrid) register here too.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from typing import Any, Protocol

from onsite.errors import UsageError
from onsite.planning.allocate import allocate_grounded, allocate_random
from onsite.planning.decompose import decompose_by_lexicon
from onsite.planning.lexicon import Lexicon
from onsite.planning.sequence import GroundedSequencer, Sequencer
from onsite.planning.types import Allocation, Decomposition, Subtask
from onsite.planning.view import PlanningContext, RobotView


class Planner(Protocol):
    """Decompose, allocate, sequence; plus the language-model usage it cost."""

    name: str

    def decompose(self, instruction: str, ctx: PlanningContext) -> Decomposition: ...
    def allocate(self, subtasks: list[Subtask], ctx: PlanningContext) -> Allocation: ...
    def sequencer(self, view: RobotView, ctx: PlanningContext) -> Sequencer: ...
    def llm_usage(self) -> dict[str, int]: ...


@dataclass
class GroundedPlanner:
    """Knowledge only: lexicon decomposition, presence-grounded allocation and sequencing."""

    seed: int = 0
    name: str = "grounded"
    events: list[dict[str, Any]] = field(default_factory=list)

    def decompose(self, instruction: str, ctx: PlanningContext) -> Decomposition:
        return decompose_by_lexicon(instruction, Lexicon(ctx.labels))

    def allocate(self, subtasks: list[Subtask], ctx: PlanningContext) -> Allocation:
        return allocate_grounded(subtasks, ctx)

    def sequencer(self, view: RobotView, ctx: PlanningContext) -> Sequencer:
        return GroundedSequencer(view)

    def llm_usage(self) -> dict[str, int]:
        return {"calls": 0, "prompt_tokens": 0, "completion_tokens": 0}


@dataclass
class RandomPlanner(GroundedPlanner):
    """The paper's lower bound: balanced random allocation; decomposition and sequencing grounded."""

    name: str = "random"

    def allocate(self, subtasks: list[Subtask], ctx: PlanningContext) -> Allocation:
        return allocate_random(subtasks, ctx, self.seed)


PlannerFactory = Callable[..., Planner]
PLANNERS: dict[str, PlannerFactory] = {"grounded": GroundedPlanner, "random": RandomPlanner}


def make_planner(name: str, *, seed: int = 0, **options: Any) -> Planner:
    """Build a registered planner; an unknown name lists the known ones."""
    if name not in PLANNERS:
        raise UsageError(f"unknown planner {name!r}: use one of {', '.join(PLANNERS)}")
    return PLANNERS[name](seed=seed, **options)
