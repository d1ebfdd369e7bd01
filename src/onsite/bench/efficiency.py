"""The efficiency study: Experiment 1's tasks executed in the simulator, against two references.

Per task: completion (every target delivered), makespan, travel distance (door-graph metres
of successful navigations) and skill calls; for each registered planner and for the
``single_robot`` and ``oracle`` references of ``onsite.bench.oracle``.
"""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

from pydantic import BaseModel

from onsite.bench.oracle import OraclePlanner, SingleRobotPlanner
from onsite.bench.planners import build_planner, task_seed
from onsite.bench.summary import mean_ci
from onsite.bench.tasks import Task, run_grid
from onsite.core.documents import JsonObject
from onsite.knowledge import KnowledgeSet
from onsite.maps import ZoneMap
from onsite.pipeline import RunResult, run_simulated
from onsite.planning.planners.base import PlannerProtocol as Planner
from onsite.scenario import Scenario
from onsite.sim.household import SimulatedHousehold

REFERENCES = ("single_robot", "oracle")
METRICS = ("makespan", "travel", "skill_calls")


class RunRecord(BaseModel):
    """One task executed by one planner."""

    planner: str
    seed: int
    id: str
    type: str
    objects: list[str]
    success: bool
    delivered: list[str]
    makespan: float
    travel: float
    skill_calls: int
    llm_calls: int
    llm_cached_calls: int = 0


def travel_distance(result: RunResult, scenario: Scenario) -> float:
    """Door-graph metres of every robot's successful navigations, from its start room."""
    world = SimulatedHousehold(scenario)
    total = 0.0
    for robot, trace in result.robots.items():
        zone_map, here = ZoneMap.for_robot(scenario.site, robot), scenario.robots[robot].start
        for step in trace.steps:
            if step.skill == "navigation" and step.outcome == "succeeded":
                room = world.resolve_place(robot, step.argument) or step.argument
                total += zone_map.distance(here, room)
                here = room
    return round(total, 3)


def make_runner(name: str, seed: int, scenario: Scenario, model: Any = None) -> Planner:
    """A registered planner, or one of the ground-truth references."""
    if name == "oracle":
        return OraclePlanner(scenario, seed=seed)
    if name == "single_robot":
        return SingleRobotPlanner(scenario, seed=seed)
    return build_planner(name, seed, model)


def run_task(task: Task, index: int, name: str, seed: int, scenario: Scenario,
             knowledge: KnowledgeSet, model: Any = None) -> RunRecord:
    """Execute one task with one planner (simulator seeded per task, the same for all planners)."""
    ts = task_seed(seed, index)
    result = run_simulated(task.instruction, scenario, knowledge, make_runner(name, ts, scenario, model),
                             seed=ts)
    return RunRecord(
        planner=name, seed=seed, id=task.id, type=task.type, objects=task.objects,
        success=all(o in result.delivered for o in task.objects), delivered=result.delivered,
        makespan=result.makespan, travel=travel_distance(result, scenario),
        skill_calls=sum(len(t.steps) for t in result.robots.values()),
        llm_calls=int(result.llm.get("calls", 0)),
        llm_cached_calls=int(result.llm.get("cached_calls", 0)),
    )


def run_efficiency(scenario: Scenario, knowledge: KnowledgeSet, planners: list[str],
                   task_sets: dict[int, list[Task]], *, model: Any = None,
                   progress: Callable[[int, int], None] | None = None) -> list[RunRecord]:
    """Every planner and reference on every task of every seed's set."""
    names = [*planners, *[r for r in REFERENCES if r not in planners]]
    return run_grid(task_sets, names, lambda task, index, name, seed: run_task(
        task, index, name, seed, scenario, knowledge, model), progress)


def summarize_efficiency(records: list[RunRecord]) -> dict[str, JsonObject]:
    """Per planner: completion, objects delivered, means with 95% CIs, ratios to the references."""
    names = list(dict.fromkeys(r.planner for r in records))
    by = {n: {(r.seed, r.id): r for r in records if r.planner == n} for n in names}
    out: dict[str, JsonObject] = {}
    for n in names:
        rs = list(by[n].values())
        targets = sum(len(r.objects) for r in rs)
        out[n] = {
            "tasks": len(rs),
            "completion": sum(r.success for r in rs) / max(len(rs), 1),
            "objects_delivered": sum(len(set(r.delivered) & set(r.objects)) for r in rs) / max(targets, 1),
            **{m: list(mean_ci([float(getattr(r, m)) for r in rs])) for m in METRICS},
            "llm_calls_per_task": sum(r.llm_calls for r in rs) / max(len(rs), 1),
            "cached_calls_per_task": sum(r.llm_cached_calls for r in rs) / max(len(rs), 1),
        }
        for ref in REFERENCES:
            if ref in by and ref != n:
                out[n][f"vs_{ref}"] = paired_ratios(by[n], by[ref])
    return out


def paired_ratios(mine: dict[tuple[int, str], RunRecord],
                  ref: dict[tuple[int, str], RunRecord]) -> dict[str, float | None]:
    """Metric ratios mine/ref: over the tasks both completed (``makespan``...) and over all
    tasks (``makespan_all``...); None when undefined."""
    both = [k for k, r in mine.items() if r.success and k in ref and ref[k].success]
    every = [k for k in mine if k in ref]
    out: dict[str, float | None] = {"paired_tasks": float(len(both))}
    for m in METRICS:
        out[m] = _ratio(mine, ref, both, m)
        out[f"{m}_all"] = _ratio(mine, ref, every, m)
    return out


def _ratio(mine: dict[tuple[int, str], RunRecord], ref: dict[tuple[int, str], RunRecord],
           keys: list[tuple[int, str]], metric: str) -> float | None:
    a = sum(float(getattr(mine[k], metric)) for k in keys)
    b = sum(float(getattr(ref[k], metric)) for k in keys)
    return round(a / b, 4) if keys and b > 0 else None
