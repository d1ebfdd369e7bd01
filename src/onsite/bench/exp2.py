"""Experiment 2: "Get ready for a field trip." on the RoboCup @Home-style arena, end to end."""

from __future__ import annotations

from pydantic import BaseModel

from onsite.core.documents import JsonObject
from onsite.knowledge import KnowledgeSet
from onsite.pipeline import RunResult, run_simulated
from onsite.planning.planners.base import PlannerProtocol as Planner
from onsite.runs import RunHooks
from onsite.scenario import Scenario
from onsite.sim.faults import Fault

EXP2_INSTRUCTION = "Get ready for a field trip."
EXP2_SCENARIO = "robocup_arena"
EXP2_KNOWLEDGE = "learned"
# What the paper's GPT-4 inferred and allocated (Experiment 2), for comparison only.
PAPER_EXP2 = {"robot1": ["bag", "snacks"], "robot2": ["water_bottle", "fruit_juice"]}


class Exp2Report(BaseModel):
    """What ``onsite bench exp2 --json`` writes: the configuration and the whole run."""

    config: JsonObject
    result: RunResult
    inferred: list[str]
    allocated: dict[str, list[str]]


def allocated_objects(result: RunResult) -> dict[str, list[str]]:
    """The objects each robot was given at first (before any reallocation), in scenario order."""
    first = {}
    for move in reversed(result.reallocations):
        first[move.subtask] = move.from_robot
    out: dict[str, list[str]] = {r: [] for r in result.robots}
    for st in result.subtasks:
        a = result.allocation.get(st.id)
        robot = first.get(st.id, a.robot if a is not None else None)
        if robot is not None:
            out.setdefault(robot, []).append(st.object)
    return out


def run_exp2(scenario: Scenario, knowledge: KnowledgeSet, planner: Planner, *,
             instruction: str = EXP2_INSTRUCTION, seed: int = 0, faults: list[Fault] | None = None,
             config: JsonObject | None = None, hooks: RunHooks | None = None) -> Exp2Report:
    """Run the instruction on the simulated arena (faults injected); never waits on a halted robot."""
    result = run_simulated(instruction, scenario, knowledge, planner,
                             knowledge_name=str((config or {}).get("knowledge", "")), seed=seed,
                             faults=faults, hooks=hooks)
    record = {"scenario": scenario.name, "planner": planner.name, "instruction": instruction,
              "seed": seed, "faults": [f"{f.robot}:{f.kind}" + (f":{f.arg}" if f.arg else "")
                                       for f in faults or []], **(config or {})}
    return Exp2Report(config=record, result=result,
                      inferred=[st.object for st in result.subtasks],
                      allocated=allocated_objects(result))
