"""Experiment 1: plan every task with every planner (no execution) and score the allocations."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from pydantic import BaseModel

from onsite.bench.journal import run_kept
from onsite.bench.planners import build_planner, task_seed, usage_delta, usage_of
from onsite.bench.score import TaskScore, task_score
from onsite.bench.summary import summarize
from onsite.bench.tasks import Task, generate_tasks, run_grid
from onsite.context import PlanningContext, planning_view
from onsite.core.documents import JsonObject
from onsite.knowledge import KnowledgeSet
from onsite.pipeline import plan
from onsite.scenario import Scenario

Progress = Callable[[int, int], None]


class Exp1Report(BaseModel):
    """What ``onsite bench exp1 --json`` writes: configuration, summary, every task's result."""

    config: JsonObject
    summary: dict[str, JsonObject]
    tasks: list[JsonObject]


def task_sets(scenario: Scenario, seeds: list[int], fixed: list[Task] | None) -> dict[int, list[Task]]:
    """The task set of each seed: regenerated per seed, or the same fixed set for every seed."""
    return {s: list(fixed) if fixed is not None else generate_tasks(scenario, s) for s in seeds}


def plan_task(task: Task, index: int, name: str, seed: int, ctx: PlanningContext,
              scenario: Scenario, model: Any = None) -> TaskScore:
    """Plan one task with a fresh planner seeded for this task, and score it."""
    ts = task_seed(seed, index)
    planner = build_planner(name, ts, model)
    before = usage_of(planner)
    started = time.perf_counter()
    decomposition, allocation = plan(task.instruction, ctx, planner)
    seconds = time.perf_counter() - started
    score = task_score(task, name, (seed, ts), decomposition, allocation, scenario)
    score.llm = usage_delta(before, usage_of(planner))
    score.seconds = round(seconds, 4)
    return score


def run_exp1(scenario: Scenario, knowledge: KnowledgeSet, planners: list[str], seeds: list[int],
             *, tasks: list[Task] | None = None, model: Any = None,
             config: JsonObject | None = None, progress: Progress | None = None,
             journal: Path | None = None) -> Exp1Report:
    """Every planner on every seed's task set; ``progress(done, total)`` after each plan, and each
    score appended to ``journal`` (JSONL) as it is made. Stopped with Ctrl-C, the report covers
    the plans finished and its config says ``"interrupted": true``."""
    ctx = planning_view(scenario.site, knowledge)
    sets = task_sets(scenario, seeds, tasks)

    def run(keep: Callable[[TaskScore], None]) -> list[TaskScore]:
        def one(task: Task, index: int, name: str, seed: int) -> TaskScore:
            score = plan_task(task, index, name, seed, ctx, scenario, model)
            keep(score)
            return score

        return run_grid(sets, planners, one, progress)

    scores, stopped = run_kept(run, lambda done: done, journal)
    extra = {**(config or {}), "interrupted": True} if stopped else config
    return exp1_report(scenario, planners, seeds, scores, model=model, config=extra)


def exp1_report(scenario: Scenario, planners: list[str], seeds: list[int], scores: list[TaskScore],
                *, model: Any = None, config: JsonObject | None = None) -> Exp1Report:
    """The report of these scores (all of a run's, or those finished before it was stopped)."""
    return Exp1Report(config=_config(scenario, planners, seeds, model, config),
                      summary=summarize(scores, planners, seeds), tasks=_by_task(scores))


def _config(scenario: Scenario, planners: list[str], seeds: list[int], model: Any,
            extra: JsonObject | None) -> JsonObject:
    return {"planners": planners, "model": getattr(model, "name", None), "knowledge": None,
            "scenario": scenario.name, "seeds": seeds, **(extra or {})}


def _by_task(scores: list[TaskScore]) -> list[JsonObject]:
    """One record per (seed, task) with every planner's result under ``results``."""
    out: dict[tuple[int, str], JsonObject] = {}
    for s in scores:
        rec = out.setdefault((s.seed, s.id), {"seed": s.seed, "id": s.id, "type": s.type,
                                              "instruction": s.instruction, "objects": s.objects,
                                              "results": {}})
        rec["results"][s.planner] = s.model_dump(
            exclude={"planner", "seed", "id", "type", "instruction", "objects"})
    return list(out.values())
