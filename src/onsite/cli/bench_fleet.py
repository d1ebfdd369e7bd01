"""`onsite bench fleet`: multi-object tasks on fleets of 2-16 robots, against an optimal oracle."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from onsite.cli.app import DEFAULT_KNOWLEDGE, JsonFlag, KnowledgeOpt
from onsite.cli.bench import (
    OutJsonOpt,
    PlannersOpt,
    SeedOpt,
    _model_for,
    _names,
    _progress,
    _table,
    _write_json,
    bench_app,
    err_console,
)
from onsite.cli.options import BaseUrlOption, ModelOption, NoCacheOption, TimeoutOption, TranscriptOption
from onsite.errors import UsageError

DEFAULT_SCENARIOS = "shared_floor_home,paper_house,generated:8,generated:16"


@bench_app.command("fleet")
def fleet_command(
    planners: PlannersOpt = "grounded,random,optimal",
    scenarios: Annotated[str, typer.Option(
        "--scenarios", metavar="A,B,...", help="Scenarios: built-in names, files, or generated:N "
        f"(N robots). Default {DEFAULT_SCENARIOS}.")] = DEFAULT_SCENARIOS,
    tasks: Annotated[int, typer.Option("--tasks", metavar="N", min=1, max=1000,
                                       help="Tasks per scenario.")] = 10,
    min_objects: Annotated[int, typer.Option("--min-objects", min=1, max=100)] = 4,
    max_objects: Annotated[int, typer.Option("--max-objects", min=1, max=100)] = 12,
    failure_rate: Annotated[float, typer.Option(
        "--failure-rate", metavar="P", help="Every skill fails with probability P in the "
        "simulator.")] = 0.0,
    knowledge: KnowledgeOpt = DEFAULT_KNOWLEDGE,
    seed: SeedOpt = 0,
    model: ModelOption = None,
    base_url: BaseUrlOption = None,
    no_cache: NoCacheOption = False,
    transcript: TranscriptOption = None,
    timeout: TimeoutOption = None,
    as_json: JsonFlag = False,
    out: OutJsonOpt = None,
    plot: Annotated[Path | None, typer.Option("--plot", metavar="PNG", dir_okay=False,
                                              help="Write the figure (PNG).")] = None,
) -> None:
    """Efficiency where it matters: success, makespan ÷ optimal oracle, travel, planning time."""
    from onsite.bench.fleet import fleet_rows, knowledge_for, run_fleet, summarize_fleet
    from onsite.bench.fleet_sites import fleet_scenario, with_failure_rate
    from onsite.cli.render import console

    if min_objects > max_objects:
        raise UsageError(f"--min-objects {min_objects} is above --max-objects {max_objects}")
    names = _names(planners)
    specs = [s.strip() for s in scenarios.split(",") if s.strip()]
    if not specs:
        raise UsageError(f"--scenarios {scenarios!r} names no scenario: give names like "
                         "shared_floor_home,generated:8")
    chosen = {}
    for spec in specs:
        sc = with_failure_rate(fleet_scenario(spec, seed), failure_rate)
        chosen[spec] = (sc, knowledge_for(sc, spec, knowledge, seed))
    lm = _model_for(names, (model, base_url, no_cache, transcript, timeout))
    with _progress("fleet") as progress:
        records = run_fleet(chosen, names, tasks, seed, min_objects=min_objects,
                            max_objects=max_objects, model=lm, progress=progress)
    summary = summarize_fleet(records)
    config = {"scenarios": specs, "planners": names, "tasks": tasks, "seed": seed,
              "objects": [min_objects, max_objects], "failure_rate": failure_rate,
              "knowledge": knowledge, "model": lm.name if lm else None}
    if not as_json:
        console.print(f"[bold]Fleet[/]: {tasks} tasks of {min_objects}-{max_objects} objects per "
                      f"scenario, seed {seed}, failure rate {failure_rate:g}; means ± 95% CI; "
                      "÷ oracle over tasks both completed.")
        console.print(_table(fleet_rows(summary), "Executed in the simulator"))
    _write_json(out, {"config": config, "summary": summary,
                      "tasks": [r.model_dump() for r in records]}, stdout=as_json)
    if plot is not None:
        from onsite.bench.fleet_plot import plot_fleet

        plot_fleet(summary, plot)
        err_console.print(f"wrote {plot}")
