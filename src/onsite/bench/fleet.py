"""``onsite bench fleet``: multi-object instructions where efficiency matters, against a bound.

Per scenario, tasks of ``min_objects`` to ``max_objects`` objects (any object some robot able to
retrieve can reach), run in the simulator by every planner and by ``OptimalOracle``. Per run:
success, makespan and its ratio to the oracle's, travel, skill calls, planning time (decompose
and allocate) and language-model prompt tokens. This module reads ground truth: only the
benchmark may.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

import numpy as np
from pydantic import BaseModel

from onsite.bench.calibration import predicted_makespan, predicted_success
from onsite.bench.efficiency import travel_distance
from onsite.bench.fleet_oracle import OptimalOracle
from onsite.bench.oracle import truth_knowledge
from onsite.bench.planners import build_planner, task_seed
from onsite.bench.summary import mean_ci
from onsite.context import planning_view
from onsite.core.documents import JsonObject
from onsite.core.tasks import SubtaskStatus
from onsite.knowledge import KnowledgeSet
from onsite.pipeline import run_simulated
from onsite.runs import RunHooks
from onsite.scenario import Scenario

ORACLE = "oracle"


class FleetTask(BaseModel):
    """One instruction and its objects."""

    id: str
    instruction: str
    objects: list[str]


class FleetRecord(BaseModel):
    """One task run by one planner on one scenario."""

    scenario: str
    robots: int
    planner: str
    task: str
    objects: int
    success: bool
    delivered: int
    makespan: float
    travel: float
    skill_calls: int
    planning_seconds: float
    prompt_tokens: int = 0
    predicted: list[float] = []
    observed: list[bool] = []
    predicted_makespan: float = 0.0


def fleet_tasks(scenario: Scenario, n: int, seed: int, min_objects: int = 4,
                max_objects: int = 12) -> list[FleetTask]:
    """``n`` seeded tasks naming objects by id ("Bring the kettle, the mug and the bread.")."""
    capable = [r for r in scenario.robots.values() if {"pick", "place"} <= set(r.skills)]
    reach = sorted(o.id for o in scenario.objects.values()
                   if any(o.room in scenario.zones[r.zone].rooms for r in capable))
    rng = np.random.default_rng([seed, 7])
    out = []
    for i in range(n):
        k = int(rng.integers(min_objects, max_objects + 1))
        objs = [str(o) for o in rng.choice(reach, size=min(k, len(reach)), replace=False)]
        names = [f"the {o.replace('_', ' ')}" for o in objs]
        text = f"Bring {', '.join(names[:-1])} and {names[-1]}." if len(names) > 1 else \
            f"Bring {names[0]}."
        out.append(FleetTask(id=f"f{i + 1}", instruction=text, objects=objs))
    return out


class PlanningTime:
    """The planning time of a run, from its hooks: each stage the planner enters (decompose,
    allocate, reallocate) starts the clock, each plan made stops it."""

    def __init__(self) -> None:
        self.seconds = 0.0
        self._since: float | None = None

    def stage(self, text: str) -> None:
        if self._since is None and "executing" not in text:
            self._since = time.perf_counter()

    def planned(self, plan: object) -> None:
        if self._since is not None:
            self.seconds += time.perf_counter() - self._since
            self._since = None


def run_fleet_task(task: FleetTask, index: int, name: str, seed: int, scenario: Scenario,
                   knowledge: KnowledgeSet, model: Any = None) -> FleetRecord:
    """One task, one planner; the simulator is seeded per task, the same for every planner."""
    ts = task_seed(seed, index)
    inner = OptimalOracle(seed=ts, scenario=scenario) if name == ORACLE else \
        build_planner(name, ts, model)
    timer = PlanningTime()
    result = run_simulated(task.instruction, scenario, knowledge, inner, seed=ts,
                           hooks=RunHooks(stage=timer.stage, plan=timer.planned))
    wanted = set(task.objects)
    ctx = planning_view(scenario.reported_site(),
                        truth_knowledge(scenario) if name == ORACLE else knowledge)
    done = {r.subtask for r in result.results if r.status is SubtaskStatus.DELIVERED}
    return FleetRecord(
        scenario=scenario.name, robots=len(scenario.robots), planner=name, task=task.id,
        objects=len(task.objects), success=wanted <= set(result.delivered),
        delivered=len(wanted & set(result.delivered)), makespan=result.makespan,
        travel=travel_distance(result, scenario),
        skill_calls=sum(len(t.steps) for t in result.robots.values()),
        planning_seconds=round(timer.seconds, 4),
        prompt_tokens=int(result.llm.get("prompt_tokens", 0)),
        predicted=predicted_success(result.subtasks, result.initial_allocation),
        observed=[st.id in done for st in result.subtasks],
        predicted_makespan=predicted_makespan(result.subtasks, result.initial_allocation, ctx))


def summarize_fleet(records: list[FleetRecord]) -> dict[str, JsonObject]:
    """Per scenario and planner, then per planner over every scenario (``all/PLANNER``):
    success, makespan / oracle (paired on tasks both completed), how often another planner of
    the run did better on the same task, travel, skill calls, planning time (means with 95%
    CIs)."""
    oracle = {(r.scenario, r.task): r for r in records if r.planner == ORACLE}
    better = _beaten(records)
    groups: dict[tuple[str, str], list[FleetRecord]] = {}
    for r in records:
        groups.setdefault((r.scenario, r.planner), []).append(r)
    if len({r.scenario for r in records}) > 1:
        for r in records:
            groups.setdefault(("all", r.planner), []).append(r)
    out: dict[str, JsonObject] = {}
    for (scenario, planner), rs in groups.items():
        ratios = [r.makespan / o.makespan for r in rs if r.success and
                  (o := oracle.get((r.scenario, r.task))) and o.success and o.makespan > 0]
        sizes = sorted({r.robots for r in rs})
        out[f"{scenario}/{planner}"] = {
            "scenario": scenario, "planner": planner,
            "robots": sizes[0] if len(sizes) == 1 else f"{sizes[0]}-{sizes[-1]}",
            "tasks": len(rs), "success": sum(r.success for r in rs) / len(rs),
            "completed": sum(r.success for r in rs), "paired": len(ratios),
            "makespan_vs_oracle": list(mean_ci(ratios)) if ratios else None,
            "beaten": sum(better.get((r.scenario, r.task, r.planner), 0) for r in rs),
            **{m: list(mean_ci([float(getattr(r, m)) for r in rs]))
               for m in ("makespan", "travel", "skill_calls", "planning_seconds", "prompt_tokens")},
        }
    return out


def _beaten(records: list[FleetRecord]) -> dict[tuple[str, str, str], int]:
    """Per (scenario, task, planner): 1 when another planner of the run (not the oracle) did
    better on that task: it delivered everything where this one did not, or both did and its
    makespan was lower."""
    by_task: dict[tuple[str, str], list[FleetRecord]] = {}
    for r in records:
        if r.planner != ORACLE:
            by_task.setdefault((r.scenario, r.task), []).append(r)

    def better(a: FleetRecord, b: FleetRecord) -> bool:
        return a.success and (not b.success or a.makespan < b.makespan - 1e-6)

    return {(r.scenario, r.task, r.planner): int(any(better(o, r) for o in rs if o is not r))
            for rs in by_task.values() for r in rs}


def knowledge_for(scenario: Scenario, spec: str, knowledge: str, seed: int) -> KnowledgeSet:
    """The named knowledge for built-in scenarios and files; synthetic for generated sites."""
    from onsite.bench.fleet_oracle import noisy_knowledge
    from onsite.knowledge_sets import resolve_knowledge

    if spec.startswith("generated:"):
        return noisy_knowledge(scenario, seed)
    return resolve_knowledge(knowledge, scenario, seed=seed)


def fleet_worlds(specs: str, knowledge: str, seed: int,
                 failure_rate: float = 0.0) -> dict[str, tuple[Scenario, KnowledgeSet]]:
    """The comma-separated scenarios (built-in names, files, ``generated:N``), each with every
    skill failing with ``failure_rate``, and its knowledge."""
    from onsite.bench.fleet_sites import fleet_scenario, with_failure_rate
    from onsite.errors import UsageError

    names = [s.strip() for s in specs.split(",") if s.strip()]
    if not names:
        raise UsageError(f"{specs!r} names no scenario: give names like shared_floor_home,"
                         "generated:8", param="scenarios")
    worlds = {}
    for spec in names:
        sc = with_failure_rate(fleet_scenario(spec, seed), failure_rate)
        worlds[spec] = (sc, knowledge_for(sc, spec, knowledge, seed))
    return worlds


def run_fleet(scenarios: dict[str, tuple[Scenario, KnowledgeSet]], planners: list[str],
              tasks: int, seed: int, *, min_objects: int = 4, max_objects: int = 12,
              model: Any = None,
              progress: Callable[[int, int], None] | None = None) -> list[FleetRecord]:
    """Every planner and the oracle on ``tasks`` tasks of every scenario."""
    names = [*[p for p in planners if p != ORACLE], ORACLE]
    total = len(scenarios) * tasks * len(names)
    out: list[FleetRecord] = []
    for sc, ks in scenarios.values():
        for i, task in enumerate(fleet_tasks(sc, tasks, seed, min_objects, max_objects)):
            for name in names:
                out.append(run_fleet_task(task, i, name, seed, sc, ks, model))
                if progress is not None:
                    progress(len(out), total)
    return out


def fleet_rows(summary: dict[str, JsonObject]) -> tuple[list[str], list[list[str]]]:
    """The table: one row per scenario and planner, then one per planner over all scenarios
    ("beaten": tasks on which another planner of the run did better)."""
    def pm(v: list[Any] | None, digits: int = 1) -> str:
        if not v or v[0] != v[0]:
            return "-"
        return f"{v[0]:.{digits}f}" + (f" ± {v[1]:.{digits}f}" if v[1] is not None else "")

    headers = ["scenario / planner", "robots", "tasks", "success", "makespan s", "÷ oracle",
               "beaten", "travel m", "skill calls", "planning s", "prompt tokens"]
    body = [[k, str(s["robots"]), str(s["tasks"]), f"{s['success']:.0%}", pm(s["makespan"]),
             pm(s["makespan_vs_oracle"], 3), "-" if s["planner"] == ORACLE else str(s["beaten"]),
             pm(s["travel"]), pm(s["skill_calls"]), pm(s["planning_seconds"], 3),
             pm(s["prompt_tokens"], 0)] for k, s in summary.items()]
    return headers, body
