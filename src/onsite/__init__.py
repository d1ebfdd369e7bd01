"""onsite: multi-robot task planning with distributed on-site knowledge.

The front door (names load on first use, so ``import onsite`` stays fast)::

    import onsite
    scenario = onsite.load_scenario("paper_house")
    knowledge = onsite.resolve_knowledge("learned", scenario, seed=0)   # each robot learns its own
    planner = onsite.make_planner("hybrid", model=onsite.make_model("local"))
    result = onsite.run_simulated("Find an apple and a banana", scenario, knowledge, planner)
    print(result.delivered, result.makespan)

On your own robots: ``onsite.run_instruction(instruction, site, knowledge, planner, backends)``
with one ``RobotBackend`` (or ``BlockingRobotBackend``) per robot, and ``onsite.testing`` to
check them. A planner of your own subclasses ``onsite.Planner`` (docs/architecture.md shows one)
and is registered with ``onsite.register_planner``.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from onsite.errors import OnsiteError, UsageError
from onsite.lazy import lazy

if TYPE_CHECKING:
    from onsite.context import PlanningContext, RobotView, planning_view
    from onsite.core.skills import Outcome, Skill, SkillCall
    from onsite.core.tasks import Sequencer, Subtask, SubtaskResult, SubtaskStatus
    from onsite.execution.backend import BlockingRobotBackend, RobotBackend
    from onsite.execution.clock import SimulatedClock, WallClock
    from onsite.knowledge import RobotKnowledge
    from onsite.knowledge_sets import resolve_knowledge
    from onsite.language import ChatModel, ScriptedModel, make_model
    from onsite.pipeline import run_instruction, run_simulated
    from onsite.planning import (
        Allocation,
        Assignment,
        Decomposition,
        DecompositionStatus,
        Execution,
        FailureKind,
        GroundedSequencer,
        Lexicon,
        Note,
        Planner,
        PlannerEvent,
        PlannerProtocol,
        decompose_by_lexicon,
        make_planner,
        make_subtasks,
        planner_names,
        register_planner,
    )
    from onsite.runs import (
        DeadlinePolicy,
        Fate,
        GivenPlan,
        ObjectFate,
        Plan,
        Robots,
        RunHooks,
        RunResult,
        RunSpec,
        RunStatus,
        SimulatedRobots,
        YourRobots,
        run,
    )
    from onsite.scenario import Scenario, load_scenario
    from onsite.sim.household import SimulatedHousehold
    from onsite.site import Site
    from onsite.spatial_concepts import learn_robot

_MODULES = {
    "onsite.context": ["PlanningContext", "RobotView", "planning_view"],
    "onsite.core.skills": ["Outcome", "Skill", "SkillCall"],
    "onsite.core.tasks": ["Sequencer", "Subtask", "SubtaskResult", "SubtaskStatus"],
    "onsite.execution.backend": ["BlockingRobotBackend", "RobotBackend"],
    "onsite.execution.clock": ["SimulatedClock", "WallClock"],
    "onsite.knowledge": ["RobotKnowledge"],
    "onsite.knowledge_sets": ["resolve_knowledge"],
    "onsite.language": ["ChatModel", "ScriptedModel", "make_model"],
    "onsite.pipeline": ["run_instruction", "run_simulated"],
    "onsite.runs": ["DeadlinePolicy", "Fate", "GivenPlan", "ObjectFate", "Plan", "Robots",
                    "RunHooks", "RunResult", "RunSpec", "RunStatus", "SimulatedRobots",
                    "YourRobots", "run"],
    "onsite.planning": ["Allocation", "Assignment", "Decomposition", "DecompositionStatus",
                        "Execution", "FailureKind", "GroundedSequencer", "Lexicon", "Note",
                        "Planner", "PlannerEvent", "PlannerProtocol", "decompose_by_lexicon",
                        "make_planner", "make_subtasks", "planner_names", "register_planner"],
    "onsite.scenario": ["Scenario", "load_scenario"],
    "onsite.sim.household": ["SimulatedHousehold"],
    "onsite.site": ["Site"],
    "onsite.spatial_concepts": ["learn_robot"],
}
_LAZY = {name: module for module, names in _MODULES.items() for name in names}

__all__ = [
    "Allocation",
    "Assignment",
    "BlockingRobotBackend",
    "ChatModel",
    "DeadlinePolicy",
    "Decomposition",
    "DecompositionStatus",
    "Execution",
    "FailureKind",
    "Fate",
    "GivenPlan",
    "GroundedSequencer",
    "Lexicon",
    "Note",
    "ObjectFate",
    "OnsiteError",
    "Outcome",
    "Plan",
    "Planner",
    "PlannerEvent",
    "PlannerProtocol",
    "PlanningContext",
    "RobotBackend",
    "RobotKnowledge",
    "RobotView",
    "Robots",
    "RunHooks",
    "RunResult",
    "RunSpec",
    "RunStatus",
    "Scenario",
    "ScriptedModel",
    "Sequencer",
    "SimulatedClock",
    "SimulatedHousehold",
    "SimulatedRobots",
    "Site",
    "Skill",
    "SkillCall",
    "Subtask",
    "SubtaskResult",
    "SubtaskStatus",
    "UsageError",
    "WallClock",
    "YourRobots",
    "decompose_by_lexicon",
    "learn_robot",
    "load_scenario",
    "make_model",
    "make_planner",
    "make_subtasks",
    "planner_names",
    "planning_view",
    "register_planner",
    "resolve_knowledge",
    "run",
    "run_instruction",
    "run_simulated",
]
__version__ = "0.1.0"
__getattr__, __dir__ = lazy(__name__, _LAZY, globals())
