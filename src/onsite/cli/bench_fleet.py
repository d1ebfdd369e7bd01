"""`onsite bench fleet`: multi-object tasks on fleets of 2-16 robots, against an optimal oracle."""

from __future__ import annotations

from typing import Annotated

import typer

from onsite.cli import output
from onsite.cli.app import JsonFlag, KnowledgeOpt
from onsite.cli.bench_options import OutJsonOpt, PlannersOpt, PlotOpt, SeedOpt, bench_app, planner_list
from onsite.cli.options import ModelChoice
from onsite.errors import UsageError

DEFAULT_SCENARIOS = "shared_floor_home,paper_house,generated:8,generated:16"


@bench_app.command("fleet")
def fleet_command(
    knowledge: KnowledgeOpt,
    model: ModelChoice,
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
    seed: SeedOpt = 0,
    as_json: JsonFlag = False,
    out: OutJsonOpt = None,
    plot: PlotOpt = None,
) -> None:
    """Efficiency where it matters: success, makespan ÷ optimal oracle, travel, planning time."""
    from onsite.bench.fleet import fleet_rows, knowledge_for, run_fleet, summarize_fleet
    from onsite.bench.fleet_sites import fleet_scenario, with_failure_rate

    if min_objects > max_objects:
        raise UsageError(f"--min-objects {min_objects} is above --max-objects {max_objects}")
    names = planner_list(planners)
    specs = [s.strip() for s in scenarios.split(",") if s.strip()]
    if not specs:
        raise UsageError(f"--scenarios {scenarios!r} names no scenario: give names like "
                         "shared_floor_home,generated:8")
    chosen = {}
    for spec in specs:
        sc = with_failure_rate(fleet_scenario(spec, seed), failure_rate)
        chosen[spec] = (sc, knowledge_for(sc, spec, knowledge, seed))
    lm = model.for_planners(names)
    with output.progress("fleet") as progress:
        records = run_fleet(chosen, names, tasks, seed, min_objects=min_objects,
                            max_objects=max_objects, model=lm, progress=progress)
    summary = summarize_fleet(records)
    config = {"scenarios": specs, "planners": names, "tasks": tasks, "seed": seed,
              "objects": [min_objects, max_objects], "failure_rate": failure_rate,
              "knowledge": knowledge, "model": lm.name if lm else None}
    output.report({"config": config, "summary": summary, "tasks": [r.model_dump() for r in records]},
                  out=out, as_json=as_json, tables=[(fleet_rows(summary), "Executed in the simulator")],
                  heading=f"[bold]Fleet[/]: {tasks} tasks of {min_objects}-{max_objects} objects per "
                  f"scenario, seed {seed}, failure rate {failure_rate:g}; means ± 95% CI; "
                  "÷ oracle over tasks both completed.")
    if plot is not None:
        from onsite.bench.fleet_plot import plot_fleet

        plot_fleet(summary, plot)
        output.wrote(plot)
