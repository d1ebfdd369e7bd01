"""`onsite bench`: the paper's experiments as benchmarks (exp1, exp2, efficiency, tasks)."""

from __future__ import annotations

import json
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.console import Console
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

import onsite.planning.planners as planners_module
from onsite import __version__
from onsite.bench.efficiency import run_efficiency, summarize_efficiency
from onsite.bench.exp1 import run_exp1, task_sets
from onsite.bench.exp2 import (
    EXP2_INSTRUCTION,
    EXP2_KNOWLEDGE,
    EXP2_SCENARIO,
    PAPER_EXP2,
    Exp2Report,
    run_exp2,
)
from onsite.bench.planners import build_planner, needs_model, parse_planners
from onsite.bench.plot import plot_exp1
from onsite.bench.tables import Rows, efficiency_rows, exp1_metric_rows, exp1_rows, paper_rows
from onsite.bench.taskio import read_tasks, write_tasks
from onsite.bench.tasks import generate_tasks
from onsite.cli.app import app
from onsite.cli.options import (
    BaseUrlOption,
    ModelOption,
    NoCacheOption,
    TranscriptOption,
    model_from_options,
)
from onsite.cli.render import console, print_run
from onsite.errors import UsageError
from onsite.knowledge_sets import DEFAULT_KNOWLEDGE, resolve_knowledge
from onsite.language import ChatModel
from onsite.planning.planners import PLANNERS
from onsite.scenario import Scenario, load_scenario
from onsite.sim.faults import FAULT_FORMS, parse_fault

bench_app = typer.Typer(help="The paper's experiments as benchmarks.", no_args_is_help=True)
app.add_typer(bench_app, name="bench")

ScenarioOpt = Annotated[str, typer.Option("--scenario", help="Built-in scenario name or YAML path.")]
KnowledgeOpt = Annotated[
    str, typer.Option("--knowledge", help="learned, paper_tables, or a knowledge JSON file/folder.")
]
SeedOpt = Annotated[int, typer.Option("--seed", help="Seed of the (first) task set, planners, simulator.")]
RepeatsOpt = Annotated[
    int, typer.Option("--repeats", min=1, help="Task sets seed..seed+K-1; means with 95% CIs.")
]
PlannersOpt = Annotated[
    str | None, typer.Option("--planners", help=f"Comma-separated; default all: {','.join(PLANNERS)}.")
]
TasksOpt = Annotated[
    Path | None, typer.Option("--tasks", help="Read the task set from this JSONL file.", dir_okay=False)
]
JsonOpt = Annotated[Path | None, typer.Option("--json", help="Write results to this JSON file.",
                                              dir_okay=False)]
err_console = Console(stderr=True)


def _table(rows: Rows, title: str) -> Table:
    headers, body = rows
    table = Table(title=title, title_justify="left")
    for i, h in enumerate(headers):
        table.add_column(h, justify="left" if i == 0 else "right", no_wrap=i == 0)
    for r in body:
        table.add_row(*r)
    return table


@contextmanager
def _progress(what: str) -> Iterator[Callable[[int, int], None]]:
    """A rich progress bar on stderr; yields the ``progress(done, total)`` callback."""
    columns = (TextColumn(what), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn())
    with Progress(*columns, console=err_console, transient=True) as bar:
        task = bar.add_task(what, total=None)
        yield lambda done, total: bar.update(task, completed=done, total=total)


def _model_for(planners: list[str], options: tuple[str | None, str | None, bool, Path | None],
               always: bool = False) -> ChatModel | None:
    """The language model, made only when a planner needs one (or ``always``); not yet set up."""
    if always or any(needs_model(p) for p in planners):
        return model_from_options(*options)
    return None


def _write_json(path: Path | None, data: dict[str, Any]) -> None:
    if path is not None:
        path.parent.mkdir(parents=True, exist_ok=True)
        path.write_text(json.dumps(data, indent=2, default=str) + "\n", encoding="utf-8")
        err_console.print(f"wrote {path}")


def _setup(scenario: str, knowledge: str, seed: int, repeats: int,
           tasks: Path | None) -> tuple[Scenario, Any, list[int], Any]:
    sc = load_scenario(scenario)
    fixed = read_tasks(tasks, sc) if tasks is not None else None
    ks = resolve_knowledge(knowledge, sc, seed=seed)
    return sc, ks, list(range(seed, seed + repeats)), fixed


def _config(sc: Scenario, knowledge: str, seed: int, tasks: Path | None,
            model: ChatModel | None, planners: list[str]) -> dict[str, Any]:
    return {"knowledge": knowledge, "knowledge_seed": seed, "scenario": sc.name,
            "tasks": str(tasks) if tasks else "generated", "model": model.name if model else None,
            "model_planners": [p for p in planners if needs_model(p)], "onsite": __version__}


@bench_app.command("exp1")
def exp1_command(
    planners: PlannersOpt = None,
    model: ModelOption = None,
    base_url: BaseUrlOption = None,
    no_cache: NoCacheOption = False,
    transcript: TranscriptOption = None,
    knowledge: KnowledgeOpt = DEFAULT_KNOWLEDGE,
    scenario: ScenarioOpt = "paper_house",
    seed: SeedOpt = 0,
    repeats: RepeatsOpt = 1,
    tasks: TasksOpt = None,
    json_path: JsonOpt = None,
    plot: Annotated[Path | None, typer.Option("--plot", help="Write the figure (PNG).",
                                              dir_okay=False)] = None,
) -> None:
    """Experiment 1: allocation success per instruction type, beside the paper's GPT-4 numbers."""
    names = parse_planners(planners)
    sc, ks, seeds, fixed = _setup(scenario, knowledge, seed, repeats, tasks)
    lm = _model_for(names, (model, base_url, no_cache, transcript))
    config = _config(sc, knowledge, seed, tasks, lm, names)
    with _progress("exp1") as progress:
        report = run_exp1(sc, ks, names, seeds, tasks=fixed, model=lm, config=config,
                          progress=progress)
    console.print(f"[bold]Experiment 1[/] on {sc.name}: knowledge {knowledge}, seeds {seeds}, "
                  f"model {config['model'] or '-'} (used by: {', '.join(config['model_planners']) or '-'})")
    console.print(_table(exp1_rows(report.summary), "Allocation success, measured by onsite (ours)"))
    console.print(_table(exp1_metric_rows(report.summary), "Accuracy and cost per instruction (ours)"))
    console.print(_table(paper_rows(), "Reported in the paper (GPT-4; not rerun here)"))
    _write_json(json_path, report.model_dump())
    if plot is not None:
        plot_exp1(report.summary, plot, f"{knowledge}, {len(seeds)} task set(s)")
        err_console.print(f"wrote {plot}")


@bench_app.command("efficiency")
def efficiency_command(
    planners: Annotated[
        str, typer.Option("--planners", help="Comma-separated planners.")
    ] = "grounded,random",
    model: ModelOption = None,
    base_url: BaseUrlOption = None,
    no_cache: NoCacheOption = False,
    transcript: TranscriptOption = None,
    knowledge: KnowledgeOpt = DEFAULT_KNOWLEDGE,
    scenario: ScenarioOpt = "paper_house",
    seed: SeedOpt = 0,
    repeats: RepeatsOpt = 1,
    tasks: TasksOpt = None,
    json_path: JsonOpt = None,
) -> None:
    """Execute Experiment 1's tasks in the simulator, against one robot alone and an oracle."""
    names = parse_planners(planners)
    sc, ks, seeds, fixed = _setup(scenario, knowledge, seed, repeats, tasks)
    lm = _model_for(names, (model, base_url, no_cache, transcript))
    with _progress("efficiency") as progress:
        records = run_efficiency(sc, ks, names, task_sets(sc, seeds, fixed), model=lm,
                                 progress=progress)
    summary = summarize_efficiency(records)
    config = {**_config(sc, knowledge, seed, tasks, lm, names), "planners": names, "seeds": seeds}
    console.print(f"[bold]Efficiency[/] on {sc.name}: knowledge {knowledge}, seeds {seeds}. Per task: "
                  "completed and delivered are rates; means ± 95% CI; ÷ oracle is the ratio of means "
                  "over tasks both completed/all tasks.")
    console.print(_table(efficiency_rows(summary), "Executed in the simulator"))
    _write_json(json_path, {"config": config, "summary": summary,
                            "tasks": [r.model_dump() for r in records]})


@bench_app.command("exp2")
def exp2_command(
    model: ModelOption = None,
    base_url: BaseUrlOption = None,
    no_cache: NoCacheOption = False,
    transcript: TranscriptOption = None,
    planner: Annotated[str | None, typer.Option("--planner", help=f"One of: {', '.join(PLANNERS)}.")] = None,
    seed: SeedOpt = 0,
    fault: Annotated[list[str] | None, typer.Option("--fault", help=f"Inject: {FAULT_FORMS}.")] = None,
    instruction: Annotated[str, typer.Option("--instruction", help="Override the instruction.")] = (
        EXP2_INSTRUCTION
    ),
    knowledge: KnowledgeOpt = EXP2_KNOWLEDGE,
    scenario: ScenarioOpt = EXP2_SCENARIO,
    json_path: JsonOpt = None,
) -> None:
    """Experiment 2: "Get ready for a field trip." on the RoboCup-style arena, end to end."""
    if not instruction.strip():
        raise UsageError("the instruction is empty: give --instruction TEXT or leave it out")
    name = parse_planners(planner or _default_planner())[0]
    sc = load_scenario(scenario)
    faults = [parse_fault(f, list(sc.robots)) for f in fault or []]
    lm = _model_for([name], (model, base_url, no_cache, transcript), always=model is not None)
    chosen = build_planner(name, seed, lm, optional_model=True)
    ks = resolve_knowledge(knowledge, sc, seed=seed)
    config = {"knowledge": knowledge, "model": lm.name if lm else None, "onsite": __version__}
    report = run_exp2(sc, ks, chosen, instruction=instruction, seed=seed, faults=faults,
                      config=config)
    _print_exp2(report)
    _write_json(json_path, report.model_dump(mode="json"))


def _print_exp2(report: Exp2Report) -> None:
    """The configuration, inferred objects and allocation (beside the paper's), then the run."""
    c = report.config
    faults = f", faults {', '.join(c['faults'])}" if c["faults"] else ""
    console.print(f"[bold]Experiment 2[/] on {c['scenario']}: planner {c['planner']}, model "
                  f"{c['model'] or '-'}, knowledge {c['knowledge']}, seed {c['seed']}{faults}")
    allocated = "; ".join(f"{r}: {', '.join(o) or '-'}" for r, o in report.allocated.items())
    console.print(f"Inferred objects: {', '.join(report.inferred) or 'none'}; allocated {allocated}")
    paper = "; ".join(f"{r}: {', '.join(o)}" for r, o in PAPER_EXP2.items())
    console.print(f"[dim]Paper (GPT-4, real robots): {paper}[/]")
    print_run(report.result)


def _default_planner() -> str:
    """The default planner of ``onsite run`` (when it defines one), else the grounded planner."""
    return str(getattr(planners_module, "DEFAULT_PLANNER", "grounded"))


@bench_app.command("tasks")
def tasks_command(
    out: Annotated[Path, typer.Option("--out", help="Write the task set here (JSONL).", dir_okay=False)],
    seed: SeedOpt = 0,
    scenario: ScenarioOpt = "paper_house",
) -> None:
    """Write Experiment 1's task set for a seed, to fix, share and rerun it (--tasks FILE)."""
    sc = load_scenario(scenario)
    items = generate_tasks(sc, seed)
    write_tasks(items, out)
    err_console.print(f"wrote {len(items)} tasks (scenario {sc.name}, seed {seed}) to {out}")
