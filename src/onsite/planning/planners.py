"""Planners: one object per method, chosen by name (``onsite run --planner NAME``).

A planner decomposes an instruction, allocates the subtasks and makes each robot's
sequencer. ``grounded`` and ``random`` need no language model (``grounded`` uses one, when
given, as a commonsense prior for ambiguous instructions and objects no robot has seen); the
language-model planners live in ``llm_planners``. Names map to classes in ``registry``.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, Protocol

from onsite.language import ChatModel, ModelError, Usage
from onsite.planning.allocate import allocate_grounded, allocate_random
from onsite.planning.decompose import decompose_by_lexicon
from onsite.planning.lexicon import Lexicon
from onsite.planning.llm_allocate import place_likelihoods
from onsite.planning.llm_decompose import infer_decomposition
from onsite.planning.sequence import GroundedSequencer, Sequencer
from onsite.planning.types import Allocation, Assignment, Decomposition, Subtask
from onsite.planning.view import PlanningContext, RobotView


class Planner(Protocol):
    """Decompose, allocate, sequence; plus what the language model cost and what happened."""

    @property
    def name(self) -> str: ...
    @property
    def events(self) -> list[dict[str, Any]]: ...

    def decompose(self, instruction: str, ctx: PlanningContext) -> Decomposition: ...
    def allocate(self, subtasks: list[Subtask], ctx: PlanningContext) -> Allocation: ...
    def sequencer(self, view: RobotView, ctx: PlanningContext) -> Sequencer: ...
    def llm_usage(self) -> dict[str, int]: ...


@dataclass
class GroundedPlanner:
    """Knowledge first: lexicon decomposition, presence-grounded allocation and sequencing.

    With a model, ambiguous instructions are resolved by it (anchored to known labels) and
    an object no robot has seen goes to the robot whose places suit it by common sense.
    """

    seed: int = 0
    model: ChatModel | None = None
    name: str = "grounded"
    events: list[dict[str, Any]] = field(default_factory=list)

    def decompose(self, instruction: str, ctx: PlanningContext) -> Decomposition:
        found = decompose_by_lexicon(instruction, Lexicon(ctx.labels))
        if found.subtasks or self.model is None:
            return found
        return infer_decomposition(instruction, ctx, self.model, self.events)

    def allocate(self, subtasks: list[Subtask], ctx: PlanningContext) -> Allocation:
        alloc = allocate_grounded(subtasks, ctx)
        if self.model is not None and self.model.can_score:
            for st in subtasks:
                if st.id in alloc and alloc[st.id].unknown:
                    alloc[st.id] = self._commonsense_prior(st, ctx, alloc[st.id])
        return alloc

    def sequencer(self, view: RobotView, ctx: PlanningContext) -> Sequencer:
        return GroundedSequencer(view)

    def llm_usage(self) -> dict[str, int]:
        """Calls (cached and failed ones included, and counted apart) and uncached tokens."""
        return (self.model.usage if self.model is not None else Usage()).counts()

    def _commonsense_prior(self, st: Subtask, ctx: PlanningContext, a: Assignment) -> Assignment:
        if self.model is None:
            return a
        try:
            best = place_likelihoods(st.object, ctx, self.model)
        except ModelError as err:
            self.events.append({"stage": "allocate", "event": "scoring failed", "problem": str(err)})
            return a
        if not best:
            return a
        robot = max(best, key=lambda r: best[r][1])
        return Assignment(robot=robot, unknown=True, scores={r: round(s, 3) for r, (_, s) in
                                                             best.items()},
                          reason=f"no robot has seen {st.object}: commonsense prior puts it in "
                                 f"the {best[robot][0]} ({robot})")


@dataclass
class RandomPlanner(GroundedPlanner):
    """The paper's lower bound: balanced random allocation; decomposition and sequencing grounded."""

    name: str = "random"

    def allocate(self, subtasks: list[Subtask], ctx: PlanningContext) -> Allocation:
        return allocate_random(subtasks, ctx, self.seed)
