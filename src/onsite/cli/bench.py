"""`onsite bench exp1|efficiency|tasks`: Experiment 1 planned and executed, and its task sets.

The library is imported inside the commands, so ``onsite --help`` stays fast.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from onsite.cli import names, output
from onsite.cli.app import JsonFlag, KnowledgeOpt, ScenarioOpt, seed_option
from onsite.cli.bench_options import (
    OutJsonOpt,
    PlannersOpt,
    PlotOpt,
    RepeatsOpt,
    SeedOpt,
    TasksOpt,
    bench_app,
    planner_list,
    planners_option,
)
from onsite.cli.groups import OptionGroup
from onsite.cli.options import ModelChoice
from onsite.core.documents import JsonObject

if TYPE_CHECKING:
    from onsite.bench.exp1 import Exp1Report
    from onsite.bench.tasks import Task
    from onsite.knowledge import KnowledgeSet
    from onsite.language import ChatModel
    from onsite.scenario import Scenario


@dataclass(frozen=True)
class TaskSets(OptionGroup):
    """Which task sets to plan, in which home, with which knowledge."""

    knowledge: KnowledgeOpt
    scenario: ScenarioOpt
    seed: SeedOpt = 0
    repeats: RepeatsOpt = 1
    tasks: TasksOpt = None

    @property
    def seeds(self) -> list[int]:
        """The seed of each task set."""
        return list(range(self.seed, self.seed + self.repeats))

    def load(self) -> tuple[Scenario, KnowledgeSet, list[Task] | None]:
        """The scenario, the knowledge and the fixed task set (None: generated per seed)."""
        from onsite.bench.taskio import read_tasks
        from onsite.knowledge_sets import resolve_knowledge
        from onsite.scenario import load_scenario

        sc = load_scenario(self.scenario)
        fixed = read_tasks(self.tasks, sc) if self.tasks is not None else None
        return sc, resolve_knowledge(self.knowledge, sc, seed=self.seed), fixed

    def config(self, sc: Scenario, model: ChatModel | None, planners: list[str]) -> JsonObject:
        """What the JSON records of the run's configuration."""
        from onsite import __version__
        from onsite.bench.planners import needs_model

        return {"knowledge": self.knowledge, "knowledge_seed": self.seed, "scenario": sc.name,
                "tasks": str(self.tasks) if self.tasks else "generated",
                "model": model.name if model else None,
                "model_planners": [p for p in planners if needs_model(p)], "onsite": __version__}


@bench_app.command("exp1")
def exp1_command(
    sets: TaskSets,
    planners: Annotated[str, planners_option(default_factory=names.model_free_planners)],
    model: ModelChoice,
    as_json: JsonFlag = False,
    out: OutJsonOpt = None,
    plot: PlotOpt = None,
) -> None:
    """Experiment 1: allocation success per instruction type, beside the paper's GPT-4 numbers.

    Results are appended to OUT.part as each plan finishes; Ctrl-C reports what was finished."""
    from onsite.bench.exp1 import run_exp1
    from onsite.bench.journal import journal_path

    chosen = planner_list(planners)
    sc, ks, fixed = sets.load()
    lm = model.for_planners(chosen)
    config = sets.config(sc, lm, chosen)
    journal = journal_path(out) if out is not None else None
    with output.progress("exp1") as progress:
        report = run_exp1(sc, ks, chosen, sets.seeds, tasks=fixed, model=lm, config=config,
                          progress=progress, journal=journal)
    if not as_json:
        _print_exp1(report, sets)
    output.cache_note(report.summary)
    output.write_json(out, report.model_dump(), stdout=as_json)
    if journal is not None:
        journal.unlink(missing_ok=True)
    if plot is not None:
        from onsite.bench.plot import plot_exp1

        plot_exp1(report.summary, plot, f"{sets.knowledge}, {len(sets.seeds)} task set(s)",
                  report.config)
        output.wrote(plot)
    if report.config.get("interrupted"):
        output.note(f"interrupted: reported the {len(report.tasks)} task(s) finished")
        raise typer.Exit(130)


def _print_exp1(report: Exp1Report, sets: TaskSets) -> None:
    from onsite.bench.tables import exp1_metric_rows, exp1_rows, paper_rows
    from onsite.cli.render import console

    c = report.config
    console.print(f"[bold]Experiment 1[/] on {c['scenario']}: knowledge {sets.knowledge}, seeds "
                  f"{sets.seeds}, model {c['model'] or '-'} "
                  f"(used by: {', '.join(c['model_planners']) or '-'})")
    console.print(output.table(exp1_rows(report.summary), "Allocation success, measured by onsite (ours)"))
    console.print(output.table(exp1_metric_rows(report.summary), "Accuracy and cost per instruction (ours)"))
    console.print(output.table(paper_rows(), "Reported in the paper (GPT-4; not rerun here)"))


@bench_app.command("efficiency")
def efficiency_command(
    sets: TaskSets,
    model: ModelChoice,
    planners: PlannersOpt = "grounded,random",
    as_json: JsonFlag = False,
    out: OutJsonOpt = None,
) -> None:
    """Execute Experiment 1's tasks in the simulator, against one robot alone and an oracle."""
    from onsite.bench.efficiency import run_efficiency, summarize_efficiency
    from onsite.bench.exp1 import task_sets
    from onsite.bench.tables import efficiency_rows

    chosen = planner_list(planners)
    sc, ks, fixed = sets.load()
    lm = model.for_planners(chosen)
    with output.progress("efficiency") as progress:
        records = run_efficiency(sc, ks, chosen, task_sets(sc, sets.seeds, fixed), model=lm,
                                 progress=progress)
    summary = summarize_efficiency(records)
    config = {**sets.config(sc, lm, chosen), "planners": chosen, "seeds": sets.seeds}
    output.report({"config": config, "summary": summary, "tasks": [r.model_dump() for r in records]},
                  out=out, as_json=as_json, tables=[(efficiency_rows(summary), "Executed in the simulator")],
                  heading=f"[bold]Efficiency[/] on {sc.name}: knowledge {sets.knowledge}, seeds "
                  f"{sets.seeds}. Per task: completed and delivered are rates; means ± 95% CI; "
                  "÷ oracle is the ratio of means over tasks both completed/all tasks.")


@bench_app.command("tasks")
def tasks_command(
    out: Annotated[Path, typer.Option("--out", metavar="JSONL", help="Write the task set here (JSONL).",
                                      dir_okay=False)],
    scenario: ScenarioOpt,
    seed: Annotated[int, seed_option("of the task set")] = 0,
) -> None:
    """Write Experiment 1's task set for a seed, to fix, share and rerun it (--tasks FILE)."""
    from onsite.bench.taskio import tasks_text
    from onsite.bench.tasks import generate_tasks
    from onsite.scenario import load_scenario

    sc = load_scenario(scenario)
    items = generate_tasks(sc, seed)
    output.write_text(out, tasks_text(items))
    output.note(f"wrote {len(items)} tasks (scenario {sc.name}, seed {seed}) to {out}")
