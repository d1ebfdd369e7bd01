"""Planning, in stages behind one front: decompose, allocate, sequence, adapt; and the planners
composed from them.

    decompose/  an instruction into subtasks: the lexicon, inference, the language model
    allocate/   subtasks to robots: grounded or random, by the model, optimal (CP-SAT + cost)
    sequence/   each robot's next skill call: grounded, the model's dialogue, belief search
    adapt/      re-planning while the robots work: hand-over, idle robots, scouts
    planners/   the named planners, their base class ``Planner``, the registry and a wrapper

Names load on first use, so ``import onsite.planning`` stays light.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from onsite.lazy import lazy

if TYPE_CHECKING:
    from onsite.planning.adapt.adaptation import Adaptation, Move
    from onsite.planning.adapt.scout import ScoutSequencer
    from onsite.planning.allocate.cost import CostModel
    from onsite.planning.allocate.grounded import allocate_grounded, allocate_random
    from onsite.planning.allocate.optimal import Settings, allocate_optimal, annotate
    from onsite.planning.decompose.lexicon import Lexicon, decompose_by_lexicon
    from onsite.planning.events import FailureKind, Note, PlannerEvent
    from onsite.planning.planners.base import Execution, Planner, PlannerProtocol
    from onsite.planning.planners.grounded import GroundedPlanner, RandomPlanner
    from onsite.planning.planners.model import CommonsensePlanner, HybridPlanner, PaperPlanner
    from onsite.planning.planners.optimal import OptimalPlanner
    from onsite.planning.planners.registry import (
        make_planner,
        needs_model,
        planner_names,
        register_planner,
        unregister_planner,
        uses_model,
    )
    from onsite.planning.planners.wrapper import PlannerWrapper
    from onsite.planning.sequence.belief_sequencer import BeliefSequencer
    from onsite.planning.sequence.dialogue import DialogueSequencer
    from onsite.planning.sequence.grounded import GroundedSequencer
    from onsite.planning.types import (
        Allocation,
        Assignment,
        Decomposition,
        DecompositionStatus,
        make_subtasks,
    )

_MODULES = {
    "onsite.planning.adapt.adaptation": ["Adaptation", "Move"],
    "onsite.planning.adapt.scout": ["ScoutSequencer"],
    "onsite.planning.allocate.cost": ["CostModel"],
    "onsite.planning.allocate.grounded": ["allocate_grounded", "allocate_random"],
    "onsite.planning.allocate.optimal": ["Settings", "allocate_optimal", "annotate"],
    "onsite.planning.decompose.lexicon": ["Lexicon", "decompose_by_lexicon"],
    "onsite.planning.events": ["FailureKind", "Note", "PlannerEvent"],
    "onsite.planning.planners.base": ["Execution", "Planner", "PlannerProtocol"],
    "onsite.planning.planners.grounded": ["GroundedPlanner", "RandomPlanner"],
    "onsite.planning.planners.model": ["CommonsensePlanner", "HybridPlanner", "PaperPlanner"],
    "onsite.planning.planners.optimal": ["OptimalPlanner"],
    "onsite.planning.planners.registry": ["make_planner", "needs_model", "planner_names",
                                          "register_planner", "unregister_planner", "uses_model"],
    "onsite.planning.planners.wrapper": ["PlannerWrapper"],
    "onsite.planning.sequence.belief_sequencer": ["BeliefSequencer"],
    "onsite.planning.sequence.dialogue": ["DialogueSequencer"],
    "onsite.planning.sequence.grounded": ["GroundedSequencer"],
    "onsite.planning.types": ["Allocation", "Assignment", "Decomposition", "DecompositionStatus",
                              "make_subtasks"],
}
_LAZY = {name: module for module, names in _MODULES.items() for name in names}

__all__ = [
    "Adaptation", "Allocation", "Assignment", "BeliefSequencer", "CommonsensePlanner", "CostModel",
    "Decomposition", "DecompositionStatus", "DialogueSequencer", "Execution", "FailureKind",
    "GroundedPlanner", "GroundedSequencer", "HybridPlanner", "Lexicon", "Move", "Note",
    "OptimalPlanner", "PaperPlanner", "Planner", "PlannerEvent", "PlannerProtocol",
    "PlannerWrapper", "RandomPlanner", "ScoutSequencer", "Settings", "allocate_grounded",
    "allocate_optimal", "allocate_random", "annotate", "decompose_by_lexicon", "make_planner",
    "make_subtasks", "needs_model", "planner_names", "register_planner", "unregister_planner", "uses_model",
]
__getattr__, __dir__ = lazy(__name__, _LAZY, globals())
