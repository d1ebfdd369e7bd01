"""The ``optimal`` planner: makespan-optimal allocation and adaptive execution.

Decomposition is the grounded planner's (a language model, when given, only resolves ambiguous
instructions); allocation minimises the expected makespan with CP-SAT from every robot's own
knowledge (``onsite.planning.allocate.optimal``); robots search by belief and re-plan as they go.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from onsite.context import PlanningContext, RobotView
from onsite.planning.adapt.scout import ScoutSequencer
from onsite.planning.allocate.cost import CostModel
from onsite.planning.allocate.optimal import Settings, allocate_optimal
from onsite.planning.planners.grounded import GroundedPlanner
from onsite.planning.sequence.belief_sequencer import BeliefSequencer, search_tries
from onsite.planning.sequence.grounded import Sequencer
from onsite.planning.types import Allocation, Subtask


@dataclass
class OptimalPlanner(GroundedPlanner):
    """Expected-makespan allocation (CP-SAT, greedy fallback) and adaptive sequencers."""

    name: str = "optimal"
    adaptive: bool = True
    settings: Settings = field(default_factory=lambda: Settings(model=CostModel(tries=search_tries())))

    def allocate(self, subtasks: list[Subtask], ctx: PlanningContext) -> Allocation:
        return allocate_optimal(subtasks, ctx, self.settings)

    def sequencer(self, view: RobotView, ctx: PlanningContext) -> Sequencer:
        if view.can_retrieve:
            return BeliefSequencer(view, model=self.settings.model)
        return ScoutSequencer(view, model=self.settings.model)

    def adaptive_sequencer(self, view: RobotView, ctx: PlanningContext) -> Sequencer:
        """Its searching sequencers, adaptive already (the run's adaptation wires them); any
        other as the base makes it."""
        fixed = self.sequencer(view, ctx)
        if isinstance(fixed, BeliefSequencer | ScoutSequencer):
            return fixed
        return super().adaptive_sequencer(view, ctx)
