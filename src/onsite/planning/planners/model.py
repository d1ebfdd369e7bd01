"""The language-model planners: ``paper`` (the paper's method), ``commonsense`` (its baseline)
and ``hybrid`` (language understanding from the model, allocation checked by the knowledge)."""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

from onsite.context import PlanningContext, RobotView
from onsite.language import ChatModel
from onsite.planning.allocate.grounded import allocate_random
from onsite.planning.allocate.model import allocate_commonsense, allocate_paper, verify
from onsite.planning.decompose.inference import candidates_for
from onsite.planning.decompose.lexicon import Lexicon, decompose_by_lexicon
from onsite.planning.decompose.model import decomposition_of, generate_objects
from onsite.planning.events import LexiconFallback, RandomFallback
from onsite.planning.planners.grounded import GroundedPlanner
from onsite.planning.sequence.dialogue import DialogueSequencer
from onsite.planning.sequence.grounded import Sequencer
from onsite.planning.types import Allocation, Decomposition, Subtask, make_subtasks
from onsite.prompts import Tables


@dataclass(kw_only=True)
class ModelPlanner(GroundedPlanner):
    """A planner that cannot work without a language model: ``model`` is required."""

    model: ChatModel


@dataclass(kw_only=True)
class PaperPlanner(ModelPlanner):
    """The paper's pipeline: LLM decomposition, LLM allocation with the probability lists,
    LLM step-by-step planning in the dialogue format. Fallbacks are grounded and recorded."""

    name: str = "paper"
    tables: Tables = "lean"
    fixed_plans: ClassVar[str] = ("the language model plans each robot's steps in a dialogue, "
                                  "which a hand-over or a scout's sighting cannot enter")

    def decompose(self, instruction: str, ctx: PlanningContext) -> Decomposition:
        if not decompose_by_lexicon(instruction, Lexicon(ctx.labels)).subtasks and \
                candidates_for(instruction, ctx)[1] is not None:
            return super().decompose(instruction, ctx)  # it asks for a thing no robot knows
        proposal = generate_objects(instruction, ctx, self.model, self.events)
        if proposal is None:
            self.events.append(LexiconFallback())
            return super().decompose(instruction, ctx)
        subtasks = make_subtasks([o for o, _ in proposal], inferred=True)
        for st, (_, why) in zip(subtasks, proposal, strict=True):
            st.reason = why or "proposed by the model"
        return decomposition_of(subtasks)

    def allocate(self, subtasks: list[Subtask], ctx: PlanningContext) -> Allocation:
        return allocate_paper(subtasks, ctx, self.model, self.events, self.tables)

    def sequencer(self, view: RobotView, ctx: PlanningContext) -> Sequencer:
        return DialogueSequencer(view, self.model, self.events, self.tables)


@dataclass(kw_only=True)
class CommonsensePlanner(ModelPlanner):
    """The paper's baseline: allocation by common sense from place names only (no
    probabilities). Decomposition as the hybrid's (lexicon, then the model), so that only
    allocation differs."""

    name: str = "commonsense"

    def allocate(self, subtasks: list[Subtask], ctx: PlanningContext) -> Allocation:
        alloc = allocate_commonsense(subtasks, ctx, self.model, self.events)
        if alloc is None:
            self.events.append(RandomFallback())
            return allocate_random(subtasks, ctx, self.seed)
        return alloc


@dataclass(kw_only=True)
class HybridPlanner(ModelPlanner):
    """Explicit objects by the lexicon, the model for the rest (the grounded planner's
    decomposition); the model's allocation is checked against the grounded posterior and
    overridden when the knowledge clearly contradicts it. Sequencing grounded."""

    name: str = "hybrid"
    tables: Tables = "lean"

    def allocate(self, subtasks: list[Subtask], ctx: PlanningContext) -> Allocation:
        proposed = allocate_paper(subtasks, ctx, self.model, self.events, self.tables)
        return verify(proposed, subtasks, ctx, self.events)
