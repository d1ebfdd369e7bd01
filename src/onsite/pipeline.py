"""Synchronous front doors over ``onsite.runs.run``: your own backends (``run_instruction``)
and the simulated household (``run_simulated``), one instruction each."""

from __future__ import annotations

import asyncio
from collections.abc import Mapping

from onsite.execution.backend import AnyBackend
from onsite.execution.clock import Clock
from onsite.execution.executor import DEFAULT_DEADLINE, Deadline
from onsite.knowledge import KnowledgeSet
from onsite.planning import PlannerProtocol
from onsite.runs import Plan, RunHooks, RunResult, SimulatedRobots, YourRobots, run, run_spec
from onsite.runs.result import PlanHook
from onsite.runs.runner import allocate, final_results, plan
from onsite.scenario import Scenario
from onsite.sim.faults import Fault
from onsite.site import Site

__all__ = ["Plan", "PlanHook", "RunResult", "allocate", "final_results", "plan", "run_instruction",
           "run_simulated"]


def run_instruction(instruction: str, site: Site, knowledge: KnowledgeSet,
                    planner: PlannerProtocol, backends: Mapping[str, AnyBackend], *,
                    clock: Clock | None = None, deadline: Deadline = DEFAULT_DEADLINE,
                    knowledge_name: str = "", seed: int = 0, adapt: bool | None = None,
                    hooks: RunHooks | None = None) -> RunResult:
    """Plan ``instruction`` and execute it on ``backends`` (one per robot of the site)."""
    spec = run_spec(instruction=instruction, planner=planner, adapt=adapt, seed=seed,
                    knowledge_name=knowledge_name)
    robots = YourRobots(site, knowledge, backends, clock, deadline)
    return asyncio.run(run(spec, robots, hooks))


def run_simulated(instruction: str, scenario: Scenario, knowledge: KnowledgeSet,
                  planner: PlannerProtocol, *, knowledge_name: str = "", seed: int = 0,
                  faults: list[Fault] | None = None, adapt: bool | None = None,
                  hooks: RunHooks | None = None) -> RunResult:
    """Plan ``instruction`` and execute it on the simulated household, in simulated time."""
    spec = run_spec(instruction=instruction, planner=planner, adapt=adapt, seed=seed,
                    knowledge_name=knowledge_name, faults=tuple(faults or ()))
    return asyncio.run(run(spec, SimulatedRobots(scenario, knowledge), hooks))
