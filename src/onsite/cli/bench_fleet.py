"""`onsite bench fleet`: multi-object tasks on fleets of 2-16 robots, against an optimal oracle."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Annotated

import typer

from onsite.cli import output
from onsite.cli.app import JsonFlag, KnowledgeOpt
from onsite.cli.bench_options import OutJsonOpt, PlannersOpt, PlotOpt, SeedOpt, bench_app, planner_list
from onsite.cli.groups import OptionGroup, number_option
from onsite.cli.options import ModelChoice
from onsite.errors import UsageError

DEFAULT_SCENARIOS = "shared_floor_home,paper_house,generated:8,generated:16"


@dataclass(frozen=True)
class FleetTasks(OptionGroup):
    """How many tasks per scenario, of how many objects, and how often a skill fails."""

    tasks: Annotated[int, typer.Option("--tasks", metavar="N", min=1, max=1000,
                                       help="Tasks per scenario.")] = 10
    min_objects: Annotated[int, typer.Option("--min-objects", min=1, max=100)] = 4
    max_objects: Annotated[int, typer.Option("--max-objects", min=1, max=100)] = 12
    failure_rate: Annotated[float, number_option(
        "--failure-rate", low=0, high=1, metavar="P", help="Every skill fails with probability P in the "
        "simulator.")] = 0.0

    def __post_init__(self) -> None:
        if self.min_objects > self.max_objects:
            raise UsageError(f"--min-objects {self.min_objects} is above --max-objects {self.max_objects}")

    def heading(self, seed: int) -> str:
        """The line above the table."""
        return (f"[bold]Fleet[/]: {self.tasks} tasks of {self.min_objects}-{self.max_objects} "
                f"objects per scenario, seed {seed}, failure rate {self.failure_rate:g}; means ± 95% "
                "CI; ÷ oracle over tasks both completed.")


@bench_app.command("fleet")
def fleet_command(
    knowledge: KnowledgeOpt,
    model: ModelChoice,
    work: FleetTasks,
    planners: PlannersOpt = "grounded,random,optimal",
    scenarios: Annotated[str, typer.Option(
        "--scenarios", metavar="A,B,...", help="Scenarios: built-in names, files, or generated:N "
        f"(N robots). Default {DEFAULT_SCENARIOS}.")] = DEFAULT_SCENARIOS,
    seed: SeedOpt = 0,
    as_json: JsonFlag = False,
    out: OutJsonOpt = None,
    plot: PlotOpt = None,
) -> None:
    """Efficiency where it matters: success, makespan ÷ optimal oracle, travel, planning time."""
    from onsite.bench.calibration import calibration, calibration_lines
    from onsite.bench.fleet import fleet_rows, fleet_worlds, run_fleet, summarize_fleet

    names = planner_list(planners)
    worlds = fleet_worlds(scenarios, knowledge, seed, work.failure_rate)
    lm = model.for_planners(names)
    with output.progress("fleet") as progress:
        records = run_fleet(worlds, names, work.tasks, seed, min_objects=work.min_objects,
                            max_objects=work.max_objects, model=lm, progress=progress)
    summary = summarize_fleet(records)
    cal = calibration(records)
    config = {"scenarios": list(worlds), "planners": names, "tasks": work.tasks, "seed": seed,
              "objects": [work.min_objects, work.max_objects], "failure_rate": work.failure_rate,
              "knowledge": knowledge, "model": lm.name if lm else None}
    output.report({"config": config, "summary": summary, "calibration": cal,
                   "tasks": [r.model_dump() for r in records]},
                  out=out, as_json=as_json, heading=work.heading(seed),
                  tables=[(fleet_rows(summary), "Executed in the simulator")])
    if not as_json:
        from onsite.cli.render import console

        console.print("[bold]Calibration[/] (the planners' estimates against the runs):")
        for line in calibration_lines(cal):
            console.print(f"  {line}", markup=False)
    if plot is not None:
        from onsite.bench.fleet_plot import plot_fleet

        plot_fleet(summary, plot, config)
        output.wrote(plot)
