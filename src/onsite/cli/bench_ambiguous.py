"""`onsite bench ambiguous`: everyday requests that name no object, inferred and allocated."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from onsite.cli import output
from onsite.cli.app import JsonFlag, KnowledgeOpt
from onsite.cli.bench_options import OutJsonOpt, PlannersOpt, PlotOpt, SeedOpt, bench_app, planner_list
from onsite.cli.options import ModelChoice
from onsite.core.documents import JsonObject
from onsite.errors import UsageError

if TYPE_CHECKING:
    from onsite.bench.ambiguous import AmbiguousTask
    from onsite.bench.tables import Rows

HEADERS = ["planner", "requests", "acceptable set", "precision", "recall", "allocated right",
           "empty", "unknown rejected", "LLM calls", "of them cached", "tokens", "s/request"]
COLUMNS = ["requests", "acceptable_rate", "precision", "recall", "allocation", "empty",
           "unknown_rejected", "llm_calls", "cached_calls", "tokens", "seconds"]
RATES = {"acceptable_rate", "precision", "recall", "allocation", "unknown_rejected"}


def _cell(key: str, v: object) -> str:
    if v is None:
        return "-"
    return f"{float(str(v)):.0%}" if key in RATES else str(v)


def _tables(summary: dict[str, dict[str, JsonObject]]) -> list[tuple[Rows, str]]:
    """One table per part: a row per planner."""
    return [((HEADERS, [[p, *(_cell(k, f[k]) for k in COLUMNS)] for p, f in by_planner.items()]),
             f"part {part}") for part, by_planner in summary.items()]


def _load_parts(files: list[Path], scenario: str | None) -> dict[str, list[AmbiguousTask]]:
    from onsite.bench.ambiguous import part_name, read_ambiguous

    parts: dict[str, list[AmbiguousTask]] = {}
    for f in files:
        tasks = [t for t in read_ambiguous(f) if scenario is None or t.scenario == scenario]
        if tasks:
            parts.setdefault(part_name(f), []).extend(tasks)
    if not parts:
        raise UsageError(f"no request is for scenario {scenario!r}; leave --scenario out or "
                         "give a scenario the request files name")
    return parts


def _worlds(parts: dict[str, list[AmbiguousTask]], knowledge: str, seed: int) -> JsonObject:
    """Each scenario the requests name, with its knowledge; the requests checked against it."""
    from onsite.bench.ambiguous import check_tasks
    from onsite.knowledge_sets import resolve_knowledge
    from onsite.scenario import load_scenario

    used = sorted({t.scenario for ts in parts.values() for t in ts})
    scenarios = {n: load_scenario(n) for n in used}
    for part, tasks in parts.items():
        check_tasks(tasks, scenarios, f"part {part}")
    return {n: (sc, resolve_knowledge(knowledge, sc, seed=seed)) for n, sc in scenarios.items()}


@bench_app.command("ambiguous")
def ambiguous_command(
    model: ModelChoice,
    knowledge: KnowledgeOpt,
    tasks: Annotated[list[Path] | None, typer.Option(
        "--tasks", metavar="JSONL", help="Request file(s), one part each; default the dev and "
        "held-out sets in benchmarks/tasks/.", dir_okay=False)] = None,
    scenario: Annotated[str | None, typer.Option(
        "--scenario", metavar="NAME", help="Only the requests for this built-in scenario.",
        show_default=False)] = None,
    planners: PlannersOpt = "grounded",
    seed: SeedOpt = 0,
    as_json: JsonFlag = False,
    out: OutJsonOpt = None,
    plot: PlotOpt = None,
) -> None:
    """Everyday requests that name no object: acceptable inferred sets, and allocation."""
    from onsite import __version__
    from onsite.bench.ambiguous import (
        default_task_files,
        run_ambiguous,
        shown_path,
        summarize,
    )
    from onsite.bench.ambiguous_plot import plot_ambiguous
    names = planner_list(planners)
    files = list(tasks or default_task_files())
    parts = _load_parts(files, scenario)
    worlds = _worlds(parts, knowledge, seed)
    lm = model.make()
    with output.progress("ambiguous") as progress:
        scores = run_ambiguous(parts, names, worlds, seed=seed, model=lm, progress=progress)
    summary = summarize(scores)
    config = {"seed": seed, "model": lm.name, "scenarios": sorted(worlds),
              "knowledge": knowledge, "planners": names, "tasks": [shown_path(f) for f in files],
              "onsite": __version__}
    output.report({"config": config, "summary": summary, "requests": [s.model_dump() for s in scores]},
                  out=out, as_json=as_json, tables=_tables(summary),
                  heading=f"[bold]Everyday requests that name no object[/]: model {lm.name}, "
                  f"knowledge {knowledge}, seed {seed}, scenarios {', '.join(sorted(worlds))}")
    if plot is not None:
        plot_ambiguous(summary, plot, f"{config['model']}, knowledge {knowledge}")
        output.wrote(plot)
