"""The ``onsite bench`` group and the options its commands share."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated, Any

import typer

from onsite.cli.app import seed_option, sub_app

bench_app = sub_app("bench", "The paper's experiments as benchmarks.")

SeedOpt = Annotated[int, seed_option("of the (first) task set, the planners and the simulator")]
RepeatsOpt = Annotated[int, typer.Option("--repeats", min=1, max=1000, metavar="K",
                                         help="Task sets seed..seed+K-1; means with 95% CIs.")]
TasksOpt = Annotated[Path | None, typer.Option(
    "--tasks", metavar="JSONL", help="Read the task set from this JSONL file.", dir_okay=False)]
OutJsonOpt = Annotated[Path | None, typer.Option(
    "--out", metavar="JSON", help="Write the results (config, summary, every task) to this JSON file.",
    dir_okay=False)]
PlotOpt = Annotated[Path | None, typer.Option("--plot", metavar="PNG", help="Write the figure (PNG).",
                                              dir_okay=False)]


def planners_option(**kwargs: Any) -> Any:
    """``--planners`` (or ``--planner``): a comma-separated list of registered planners."""
    return typer.Option("--planners", "--planner", metavar="A,B,...",
                        help="Comma-separated planners to compare, of: ${planners}.", **kwargs)


PlannersOpt = Annotated[str, planners_option()]


def planner_list(spec: str) -> list[str]:
    """The planners a ``--planners`` value names, checked against the registry."""
    from onsite.bench.planners import parse_planners

    return parse_planners(spec)
