"""Everyday requests that name no object: are the inferred objects acceptable, and allocated right.

A task file is JSONL, one ``{"id", "scenario", "instruction", "acceptable"}`` a line. A request
succeeds when its inferred set is non-empty and every object in it is acceptable; a request
with no acceptable object names something no robot knows, and succeeds when nothing is
inferred. Allocation is right when the robot given an object has the object's true room in its
zone (ground truth: only the benchmark reads it, never a planner).
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from pydantic import BaseModel, Field, ValidationError

from onsite.bench.planners import build_planner, task_seed, usage_delta, usage_of
from onsite.bench.score import correct_robots
from onsite.bench.summary import mean_ci, wilson
from onsite.context import planning_view
from onsite.core.documents import JsonObject
from onsite.errors import UsageError, first_problem
from onsite.knowledge import KnowledgeSet
from onsite.limits import MAX_TASKS, MAX_TASKS_BYTES, check_shape, one_line, parse_json, read_text_file
from onsite.pipeline import plan
from onsite.scenario import Scenario

Progress = Callable[[int, int], None]


class AmbiguousTask(BaseModel):
    """One everyday request and the objects a person would accept for it."""

    id: str = Field(min_length=1, max_length=100)
    scenario: str = Field(min_length=1, max_length=200)
    instruction: str = Field(min_length=1, max_length=2000)
    acceptable: list[str] = Field(max_length=100)


class RequestScore(BaseModel):
    """One request planned by one planner, and how it scored."""

    part: str
    planner: str
    id: str
    scenario: str
    instruction: str
    acceptable: list[str]
    inferred: list[str]
    allocated: dict[str, str]
    notes: list[str]
    acceptable_set: bool
    true_positives: int
    allocated_right: int
    llm: dict[str, int] = Field(default_factory=dict)
    seconds: float = 0.0


def read_ambiguous(path: Path) -> list[AmbiguousTask]:
    """Read a JSONL file of requests; a bad line is a usage error naming ``file:line``; the file
    is bounded like every task file (bytes, requests, nesting)."""
    lines = read_text_file(path, "request file", MAX_TASKS_BYTES).split("\n")
    tasks: list[AmbiguousTask] = []
    seen: set[str] = set()
    for n, line in enumerate(lines, start=1):
        if line.strip():
            if len(tasks) == MAX_TASKS:
                raise UsageError(f"{path}:{n}: more than {MAX_TASKS:,} requests, the limit; split the file")
            task = _parse(line, f"{path}:{n}")
            if task.id in seen:
                raise UsageError(one_line(f"{path}:{n}: duplicate id {task.id!r}; give every request "
                                          "its own id"))
            seen.add(task.id)
            tasks.append(task)
    if not tasks:
        raise UsageError(f'{path}: no requests; write one {{"id", "scenario", "instruction", '
                         f'"acceptable"}} object a line')
    return tasks


def _parse(line: str, where: str) -> AmbiguousTask:
    data = parse_json(line, where, line=True)
    check_shape(data, where)
    try:
        return AmbiguousTask.model_validate(data)
    except ValidationError as err:
        field, msg = first_problem(err, "line")
        raise UsageError(one_line(f"{where}: {field}: {msg}")) from err


def check_tasks(tasks: list[AmbiguousTask], scenarios: dict[str, Scenario], where: str) -> None:
    """Every request's scenario is loaded and its acceptable objects are that scenario's."""
    for t in tasks:
        sc = scenarios.get(t.scenario)
        if sc is None:
            raise UsageError(f"{where}: request {t.id} is for scenario {t.scenario!r}, not among "
                             f"{', '.join(scenarios)}")
        unknown = [o for o in t.acceptable if o not in sc.objects]
        if unknown:
            raise UsageError(f"{where}: request {t.id}: unknown object(s) {', '.join(unknown)} "
                             f"for scenario {sc.name}")


def score_request(task: AmbiguousTask, part: str, planner: str, inferred: list[str],
                  allocated: dict[str, str], scenario: Scenario) -> RequestScore:
    """Acceptable set, true positives and right allocations of one planned request."""
    accept = set(task.acceptable)
    ok = not inferred if not accept else bool(inferred) and set(inferred) <= accept
    right = sum(1 for o in inferred if allocated.get(o) in correct_robots(scenario, o))
    return RequestScore(part=part, planner=planner, id=task.id, scenario=task.scenario,
                        instruction=task.instruction, acceptable=task.acceptable,
                        inferred=inferred, allocated=allocated, notes=[], acceptable_set=ok,
                        true_positives=len(set(inferred) & accept), allocated_right=right)


def run_request(task: AmbiguousTask, index: int, part: str, name: str, seed: int,
                scenario: Scenario, knowledge: KnowledgeSet, model: Any) -> RequestScore:
    """Plan one request with a fresh planner (the model shared) and score it."""
    planner = build_planner(name, task_seed(seed, index), model, optional_model=True)
    ctx = planning_view(scenario.site, knowledge)
    before = usage_of(planner)
    started = time.perf_counter()
    decomposition, allocation = plan(task.instruction, ctx, planner)
    seconds = time.perf_counter() - started
    inferred = [st.object for st in decomposition.subtasks]
    allocated = {st.object: allocation[st.id].robot for st in decomposition.subtasks
                 if st.id in allocation}
    score = score_request(task, part, name, inferred, allocated, scenario)
    score.notes = list(decomposition.notes)
    score.llm = usage_delta(before, usage_of(planner))
    score.seconds = round(seconds, 4)
    return score


def run_ambiguous(parts: dict[str, list[AmbiguousTask]], planners: list[str],
                  worlds: dict[str, tuple[Scenario, KnowledgeSet]], *, seed: int = 0,
                  model: Any = None, progress: Progress | None = None) -> list[RequestScore]:
    """Every planner on every request of every part; ``progress(done, total)`` after each."""
    total = sum(len(t) for t in parts.values()) * len(planners)
    out: list[RequestScore] = []
    for part, tasks in parts.items():
        for index, task in enumerate(tasks):
            sc, ks = worlds[task.scenario]
            for name in planners:
                out.append(run_request(task, index, part, name, seed, sc, ks, model))
                if progress is not None:
                    progress(len(out), total)
    return out


def summarize(scores: list[RequestScore]) -> dict[str, dict[str, JsonObject]]:
    """Per part, per planner: the benchmark's figures (ambiguous and unknown requests apart)."""
    out: dict[str, dict[str, JsonObject]] = {}
    for s in scores:
        out.setdefault(s.part, {}).setdefault(s.planner, {})
    for part, by_planner in out.items():
        for planner in by_planner:
            mine = [s for s in scores if s.part == part and s.planner == planner]
            by_planner[planner] = _figures(mine)
    return out


def _intervals(amb: list[RequestScore], unknown: list[RequestScore]) -> dict[str, list[float]]:
    """95% intervals: Wilson for the rates (over requests or inferred objects), Student-t for
    recall (a mean of per-request shares)."""
    inferred = sum(len(s.inferred) for s in amb)
    tp = sum(s.true_positives for s in amb)
    out = {"acceptable_rate": wilson(sum(s.acceptable_set for s in amb), len(amb)),
           "precision": wilson(tp, inferred),
           "allocation": wilson(sum(s.allocated_right for s in amb), inferred),
           "unknown_rejected": wilson(sum(s.acceptable_set for s in unknown), len(unknown))}
    mean, half = mean_ci([s.true_positives / len(s.acceptable) for s in amb])
    if half is not None:
        out["recall"] = (max(0.0, mean - half), min(1.0, mean + half))
    return {k: [round(lo, 3), round(hi, 3)] for k, (lo, hi) in out.items()}


def _figures(scores: list[RequestScore]) -> JsonObject:
    amb = [s for s in scores if s.acceptable]
    unknown = [s for s in scores if not s.acceptable]
    inferred = sum(len(s.inferred) for s in amb)
    n = max(len(scores), 1)
    return {
        "requests": len(amb),
        "acceptable_rate": _ratio(sum(s.acceptable_set for s in amb), len(amb)),
        "precision": _ratio(sum(s.true_positives for s in amb), inferred),
        "recall": _ratio(sum(s.true_positives / len(s.acceptable) for s in amb), len(amb)),
        "allocation": _ratio(sum(s.allocated_right for s in amb), inferred),
        "empty": sum(1 for s in amb if not s.inferred),
        "unknown_requests": len(unknown),
        "unknown_rejected": _ratio(sum(s.acceptable_set for s in unknown), len(unknown)),
        "llm_calls": round(sum(s.llm.get("calls", 0) for s in scores) / n, 2),
        "cached_calls": round(sum(s.llm.get("cached_calls", 0) for s in scores) / n, 2),
        "tokens": round(sum(s.llm.get("prompt_tokens", 0) + s.llm.get("completion_tokens", 0)
                            for s in scores) / n, 1),
        "seconds": round(sum(s.seconds for s in scores) / n, 3),
        "intervals": _intervals(amb, unknown),
    }


def _ratio(num: float, den: int) -> float | None:
    return round(num / den, 3) if den else None


def default_task_files() -> list[Path]:
    """The repository's development and held-out request files (from here or the source tree)."""
    names = ("ambiguous_dev.jsonl", "ambiguous_heldout.jsonl", "ambiguous_heldout2.jsonl",
             "ambiguous_heldout3.jsonl", "ambiguous_heldout4.jsonl")
    for root in (Path.cwd(), Path(__file__).resolve().parents[3]):
        found = [root / "benchmarks" / "tasks" / n for n in names]
        if all(p.is_file() for p in found):
            return found
    raise UsageError("no request files found under benchmarks/tasks/: give a tasks file", param="tasks")


def shown_path(path: Path) -> str:
    """A task file as the results record it: relative to the working folder, else its name."""
    try:
        return str(path.resolve().relative_to(Path.cwd().resolve()))
    except ValueError:
        return path.name


def part_name(path: Path) -> str:
    """A part's name from its file: ``ambiguous_dev.jsonl`` is ``dev``."""
    return path.stem.removeprefix("ambiguous_") or path.stem
