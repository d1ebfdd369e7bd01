"""The ``optimal`` planner: makespan-optimal allocation and adaptive execution.

Decomposition is the grounded planner's (a language model, when given, only resolves ambiguous
instructions); allocation minimises the expected makespan with CP-SAT from every robot's own
knowledge (``onsite.planning.optimize``); robots search by belief and re-plan as they go.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from onsite.planning.belief_scout import ScoutSequencer
from onsite.planning.belief_sequencer import FleetSequencer
from onsite.planning.optimize import Settings, allocate_optimal
from onsite.planning.planners import GroundedPlanner
from onsite.planning.sequence import Sequencer
from onsite.planning.types import Allocation, Subtask
from onsite.planning.view import PlanningContext, RobotView


@dataclass
class OptimalPlanner(GroundedPlanner):
    """Expected-makespan allocation (CP-SAT, greedy fallback) and adaptive sequencers."""

    name: str = "optimal"
    adaptive: bool = True
    settings: Settings = field(default_factory=Settings)

    def allocate(self, subtasks: list[Subtask], ctx: PlanningContext) -> Allocation:
        return allocate_optimal(subtasks, ctx, self.settings)

    def sequencer(self, view: RobotView, ctx: PlanningContext) -> Sequencer:
        if view.can_retrieve:
            return FleetSequencer(view, model=self.settings.model)
        return ScoutSequencer(view, model=self.settings.model)
