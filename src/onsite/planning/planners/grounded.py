"""Planners: one object per method, chosen by name (``onsite run --planner NAME``).

A planner decomposes an instruction, allocates the subtasks and makes each robot's sequencer
(``base.Planner``). ``grounded`` and ``random`` need no language model (``grounded`` uses one,
when given, as a commonsense prior for ambiguous instructions and objects no robot has seen);
the language-model planners live in ``planners.model``. Names map to classes in ``registry``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from onsite.context import PlanningContext
from onsite.language import ChatModel, ModelError, Usage
from onsite.planning.allocate.grounded import allocate_grounded, allocate_random
from onsite.planning.allocate.model import place_likelihoods
from onsite.planning.decompose.model import infer_decomposition
from onsite.planning.events import PlannerEvent, ScoringFailed
from onsite.planning.llm_io import failure_of
from onsite.planning.planners.base import Planner
from onsite.planning.types import Allocation, Assignment, Decomposition, Subtask


@dataclass
class GroundedPlanner(Planner):
    """Knowledge first: lexicon decomposition, presence-grounded allocation and sequencing.

    With a model, ambiguous instructions are resolved by it (anchored to known labels) and
    an object no robot has seen goes to the robot whose places suit it by common sense.
    """

    seed: int = 0
    model: ChatModel | None = None
    name: str = "grounded"
    events: list[PlannerEvent] = field(default_factory=list)

    def decompose(self, instruction: str, ctx: PlanningContext) -> Decomposition:
        found = super().decompose(instruction, ctx)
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

    def llm_usage(self) -> dict[str, int]:
        """Calls (cached and failed ones included, and counted apart) and uncached tokens."""
        return (self.model.usage if self.model is not None else Usage()).counts()

    def _commonsense_prior(self, st: Subtask, ctx: PlanningContext, a: Assignment) -> Assignment:
        if self.model is None:
            return a
        try:
            best = place_likelihoods(st.object, ctx, self.model)
        except ModelError as err:
            self.events.append(ScoringFailed(stage="allocate", failure=failure_of(err),
                                             problem=str(err)))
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
