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
check them.
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

from onsite.errors import OnsiteError, UsageError

if TYPE_CHECKING:
    from onsite.context import planning_view
    from onsite.core.skills import Outcome, Skill, SkillCall
    from onsite.execution.backend import BlockingRobotBackend, RobotBackend
    from onsite.knowledge import RobotKnowledge
    from onsite.knowledge_sets import resolve_knowledge
    from onsite.language import ChatModel, ScriptedModel, make_model
    from onsite.pipeline import RunResult, run_instruction, run_simulated
    from onsite.planning.planners.registry import make_planner
    from onsite.scenario import Scenario, load_scenario
    from onsite.sim.household import SimulatedHousehold
    from onsite.site import Site
    from onsite.spatial_concepts import learn_robot

_LAZY = {
    "Outcome": "onsite.core.skills", "Skill": "onsite.core.skills",
    "SkillCall": "onsite.core.skills", "RobotBackend": "onsite.execution.backend",
    "BlockingRobotBackend": "onsite.execution.backend", "RobotKnowledge": "onsite.knowledge",
    "resolve_knowledge": "onsite.knowledge_sets", "ChatModel": "onsite.language",
    "ScriptedModel": "onsite.language", "make_model": "onsite.language",
    "RunResult": "onsite.pipeline", "run_instruction": "onsite.pipeline",
    "run_simulated": "onsite.pipeline", "make_planner": "onsite.planning.planners.registry",
    "planning_view": "onsite.context", "Scenario": "onsite.scenario",
    "load_scenario": "onsite.scenario", "SimulatedHousehold": "onsite.sim.household",
    "Site": "onsite.site", "learn_robot": "onsite.spatial_concepts",
}

__all__ = [
    "BlockingRobotBackend",
    "ChatModel",
    "OnsiteError",
    "Outcome",
    "RobotBackend",
    "RobotKnowledge",
    "RunResult",
    "Scenario",
    "ScriptedModel",
    "SimulatedHousehold",
    "Site",
    "Skill",
    "SkillCall",
    "UsageError",
    "learn_robot",
    "load_scenario",
    "make_model",
    "make_planner",
    "planning_view",
    "resolve_knowledge",
    "run_instruction",
    "run_simulated",
]
__version__ = "0.1.0"


def __getattr__(name: str) -> Any:
    """Load a front-door name from its module on first use."""
    if name in _LAZY:
        return getattr(import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'onsite' has no attribute {name!r}")
