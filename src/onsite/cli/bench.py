"""`onsite bench`: the paper's experiments as benchmarks (exp1, exp2, efficiency, tasks).

The library is imported inside the commands, so ``onsite --help`` stays fast.
"""

from __future__ import annotations

import functools
import json
import math
from collections.abc import Callable
from contextlib import AbstractContextManager
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from onsite import __version__
from onsite.cli.app import (
    DEFAULT_KNOWLEDGE,
    DEFAULT_PLANNER,
    DEFAULT_SCENARIO,
    PLANNER_NAMES,
    FaultOpt,
    JsonFlag,
    KnowledgeOpt,
    PlannerOpt,
    ScenarioOpt,
    app,
    seed_option,
)
from onsite.cli.options import (
    BaseUrlOption,
    ModelOption,
    NoCacheOption,
    TimeoutOption,
    TranscriptOption,
    instruction_text,
    model_from_options,
)
from onsite.cli.view import HtmlOption, ObjectOption, RecordOption
from onsite.errors import UsageError

if TYPE_CHECKING:
    from rich.console import Console
    from rich.table import Table

    from onsite.bench.exp2 import Exp2Report
    from onsite.bench.tables import Rows
    from onsite.language import ChatModel
    from onsite.scenario import Scenario

bench_app = typer.Typer(help="The paper's experiments as benchmarks.", no_args_is_help=True,
                        rich_markup_mode=None)
app.add_typer(bench_app, name="bench")

EXP2_INSTRUCTION = "Get ready for a field trip."
EXP2_SCENARIO = "robocup_arena"
SeedOpt = Annotated[int, seed_option("of the (first) task set, the planners and the simulator")]
RepeatsOpt = Annotated[int, typer.Option("--repeats", min=1, max=1000, metavar="K",
                                         help="Task sets seed..seed+K-1; means with 95% CIs.")]
PlannersOpt = Annotated[str | None, typer.Option(
    "--planners", "--planner", metavar="A,B,...",
    help=f"Comma-separated planners to compare; default all: {','.join(PLANNER_NAMES)}.")]
TasksOpt = Annotated[Path | None, typer.Option(
    "--tasks", metavar="JSONL", help="Read the task set from this JSONL file.", dir_okay=False)]
OutJsonOpt = Annotated[Path | None, typer.Option(
    "--out", metavar="JSON", help="Write the results (config, summary, every task) to this JSON file.",
    dir_okay=False)]
JsonOpt = OutJsonOpt  # the name other bench commands import


@functools.cache
def _stderr() -> Console:
    """The console on stderr (rich is loaded on first use, not with the command line)."""
    from rich.console import Console

    return Console(stderr=True)


class _Stderr:
    """Stands for the stderr console until first used (the name other bench commands import)."""

    def __getattr__(self, name: str) -> Any:
        return getattr(_stderr(), name)


err_console: Any = _Stderr()


def _table(rows: Rows, title: str) -> Table:
    from rich.table import Table

    headers, body = rows
    table = Table(title=title, title_justify="left")
    for i, h in enumerate(headers):
        table.add_column(h, justify="left" if i == 0 else "right", no_wrap=i == 0)
    for r in body:
        table.add_row(*r)
    return table


def _progress(what: str) -> AbstractContextManager[Callable[[int, int], None]]:
    """A progress bar on stderr (on a terminal); yields the ``progress(done, total)`` callback."""
    from onsite.cli.progress import progress_bar

    return progress_bar(what, _stderr())


def _names(spec: str | None) -> list[str]:
    """The planners a ``--planners`` value names (all when left out; an empty list is an error)."""
    from onsite.bench.planners import parse_planners

    if spec is not None and not [n for n in spec.split(",") if n.strip()]:
        raise UsageError(f"--planners {spec!r} names no planner: give names like grounded,random "
                         "or leave the option out for all")
    return parse_planners(spec)


def _model_for(planners: list[str],
               options: tuple[Any, ...],
               always: bool = False) -> ChatModel | None:
    """The language model, made only when a planner needs one (or ``always``); not yet set up.

    ``options`` are the shared model options in ``model_from_options``' order."""
    from onsite.bench.planners import needs_model

    if always or any(needs_model(p) for p in planners):
        return model_from_options(*options)
    return None


def _cache_note(summary: dict[str, dict[str, Any]]) -> None:
    """Say when cached answers make the cost figures differ from a fresh run's."""
    calls = sum(s.get("llm_calls_per_task", 0.0) for s in summary.values())
    cached = sum(s.get("cached_calls_per_task", 0.0) for s in summary.values())
    if cached > 0:
        _stderr().print(f"[yellow]note:[/] {cached / calls:.0%} of the model calls were answered "
                          "from the response cache; token counts are of uncached calls only "
                          "(--no-cache asks the model again)")


def _finite(data: Any) -> Any:
    """``data`` with NaN and infinities as null, so the output is strict JSON."""
    if isinstance(data, float) and not math.isfinite(data):
        return None
    if isinstance(data, dict):
        return {k: _finite(v) for k, v in data.items()}
    if isinstance(data, list | tuple):
        return [_finite(v) for v in data]
    return data


def _write_json(path: Path | None, data: dict[str, Any], stdout: bool = False) -> None:
    """Write ``data`` to ``path`` (when given) and, with ``stdout``, print it there."""
    text = json.dumps(_finite(data), indent=2, default=str, allow_nan=False) + "\n"
    if path is not None:
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            path.write_text(text, encoding="utf-8")
        except OSError as err:
            raise UsageError(f"--out {path}: cannot write ({err.strerror or err}); give a writable "
                             "file path") from err
        _stderr().print(f"wrote {path}")
    if stdout:
        typer.echo(text, nl=False)


def _setup(scenario: str, knowledge: str, seed: int, repeats: int,
           tasks: Path | None) -> tuple[Scenario, Any, list[int], Any]:
    from onsite.bench.taskio import read_tasks
    from onsite.knowledge_sets import resolve_knowledge
    from onsite.scenario import load_scenario

    sc = load_scenario(scenario)
    fixed = read_tasks(tasks, sc) if tasks is not None else None
    ks = resolve_knowledge(knowledge, sc, seed=seed)
    return sc, ks, list(range(seed, seed + repeats)), fixed


def _config(sc: Scenario, knowledge: str, seed: int, tasks: Path | None,
            model: ChatModel | None, planners: list[str]) -> dict[str, Any]:
    from onsite.bench.planners import needs_model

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
    timeout: TimeoutOption = None,
    knowledge: KnowledgeOpt = DEFAULT_KNOWLEDGE,
    scenario: ScenarioOpt = DEFAULT_SCENARIO,
    seed: SeedOpt = 0,
    repeats: RepeatsOpt = 1,
    tasks: TasksOpt = None,
    as_json: JsonFlag = False,
    out: OutJsonOpt = None,
    plot: Annotated[Path | None, typer.Option("--plot", metavar="PNG", help="Write the figure (PNG).",
                                              dir_okay=False)] = None,
) -> None:
    """Experiment 1: allocation success per instruction type, beside the paper's GPT-4 numbers."""
    from onsite.bench.exp1 import run_exp1
    from onsite.bench.plot import plot_exp1
    from onsite.bench.tables import exp1_metric_rows, exp1_rows, paper_rows
    from onsite.cli.render import console

    names = _names(planners)
    sc, ks, seeds, fixed = _setup(scenario, knowledge, seed, repeats, tasks)
    lm = _model_for(names, (model, base_url, no_cache, transcript, timeout))
    config = _config(sc, knowledge, seed, tasks, lm, names)
    with _progress("exp1") as progress:
        report = run_exp1(sc, ks, names, seeds, tasks=fixed, model=lm, config=config,
                          progress=progress)
    if not as_json:
        console.print(f"[bold]Experiment 1[/] on {sc.name}: knowledge {knowledge}, seeds {seeds}, "
                      f"model {config['model'] or '-'} "
                      f"(used by: {', '.join(config['model_planners']) or '-'})")
        console.print(_table(exp1_rows(report.summary), "Allocation success, measured by onsite (ours)"))
        console.print(_table(exp1_metric_rows(report.summary),
                             "Accuracy and cost per instruction (ours)"))
        console.print(_table(paper_rows(), "Reported in the paper (GPT-4; not rerun here)"))
    _cache_note(report.summary)
    _write_json(out, report.model_dump(), stdout=as_json)
    if plot is not None:
        plot_exp1(report.summary, plot, f"{knowledge}, {len(seeds)} task set(s)")
        _stderr().print(f"wrote {plot}")


@bench_app.command("efficiency")
def efficiency_command(
    planners: PlannersOpt = "grounded,random",
    model: ModelOption = None,
    base_url: BaseUrlOption = None,
    no_cache: NoCacheOption = False,
    transcript: TranscriptOption = None,
    timeout: TimeoutOption = None,
    knowledge: KnowledgeOpt = DEFAULT_KNOWLEDGE,
    scenario: ScenarioOpt = DEFAULT_SCENARIO,
    seed: SeedOpt = 0,
    repeats: RepeatsOpt = 1,
    tasks: TasksOpt = None,
    as_json: JsonFlag = False,
    out: OutJsonOpt = None,
) -> None:
    """Execute Experiment 1's tasks in the simulator, against one robot alone and an oracle."""
    from onsite.bench.efficiency import run_efficiency, summarize_efficiency
    from onsite.bench.exp1 import task_sets
    from onsite.bench.tables import efficiency_rows
    from onsite.cli.render import console

    names = _names(planners)
    sc, ks, seeds, fixed = _setup(scenario, knowledge, seed, repeats, tasks)
    lm = _model_for(names, (model, base_url, no_cache, transcript, timeout))
    with _progress("efficiency") as progress:
        records = run_efficiency(sc, ks, names, task_sets(sc, seeds, fixed), model=lm,
                                 progress=progress)
    summary = summarize_efficiency(records)
    config = {**_config(sc, knowledge, seed, tasks, lm, names), "planners": names, "seeds": seeds}
    if not as_json:
        console.print(f"[bold]Efficiency[/] on {sc.name}: knowledge {knowledge}, seeds {seeds}. "
                      "Per task: completed and delivered are rates; means ± 95% CI; ÷ oracle is the "
                      "ratio of means over tasks both completed/all tasks.")
        console.print(_table(efficiency_rows(summary), "Executed in the simulator"))
    _write_json(out, {"config": config, "summary": summary,
                      "tasks": [r.model_dump() for r in records]}, stdout=as_json)


@bench_app.command("exp2")
def exp2_command(
    model: ModelOption = None,
    base_url: BaseUrlOption = None,
    no_cache: NoCacheOption = False,
    transcript: TranscriptOption = None,
    timeout: TimeoutOption = None,
    planner: PlannerOpt = DEFAULT_PLANNER,
    seed: Annotated[int, seed_option("for learning, the planner and the simulator")] = 0,
    fault: FaultOpt = None,
    instruction: Annotated[str, typer.Option("--instruction", metavar="TEXT",
                                             help="Override the instruction.")] = EXP2_INSTRUCTION,
    knowledge: KnowledgeOpt = DEFAULT_KNOWLEDGE,
    scenario: ScenarioOpt = EXP2_SCENARIO,
    as_json: JsonFlag = False,
    out: OutJsonOpt = None,
    record: RecordOption = None,
    record_object: ObjectOption = None,
    html: HtmlOption = None,
) -> None:
    """Experiment 2: "Get ready for a field trip." on the RoboCup-style arena, end to end."""
    from onsite.bench.exp2 import run_exp2
    from onsite.bench.planners import build_planner
    from onsite.cli.progress import WatchedPlanner, stages
    from onsite.cli.view import check_object, export_run
    from onsite.knowledge_sets import resolve_knowledge
    from onsite.scenario import load_scenario
    from onsite.sim.faults import parse_faults

    if not instruction.strip():
        raise UsageError("the instruction is empty: give --instruction TEXT or leave it out")
    instruction = instruction_text(instruction)
    name = _names(planner)[0]
    sc = load_scenario(scenario)
    check_object(record_object, sc.site)
    faults = parse_faults(fault or [], sc)
    lm = _model_for([name], (model, base_url, no_cache, transcript, timeout), always=model is not None)
    chosen = build_planner(name, seed, lm, optional_model=True)
    config = {"knowledge": knowledge, "model": lm.name if lm else None, "onsite": __version__}
    with stages(_stderr()) as show:
        show(f"loading knowledge {knowledge} (learned once per scenario and seed, then cached)")
        ks = resolve_knowledge(knowledge, sc, seed=seed)
        report = run_exp2(sc, ks, WatchedPlanner(chosen, show), instruction=instruction, seed=seed,
                          faults=faults, config=config)
    if not as_json:
        _print_exp2(report)
    _write_json(out, report.model_dump(mode="json"), stdout=as_json)
    export_run(report.result, sc.site, ks, record=record, html=html, obj=record_object)


def _print_exp2(report: Exp2Report) -> None:
    """The configuration, inferred objects and allocation (beside the paper's), then the run."""
    from onsite.bench.exp2 import PAPER_EXP2
    from onsite.cli.render import console, print_run

    c = report.config
    faults = f", faults {', '.join(c['faults'])}" if c["faults"] else ""
    console.print(f"[bold]Experiment 2[/] on {c['scenario']}: planner {c['planner']}, model "
                  f"{c['model'] or '-'}, knowledge {c['knowledge']}, seed {c['seed']}{faults}")
    allocated = "; ".join(f"{r}: {', '.join(o) or '-'}" for r, o in report.allocated.items())
    console.print(f"Inferred objects: {', '.join(report.inferred) or 'none'}; allocated {allocated}")
    paper = "; ".join(f"{r}: {', '.join(o)}" for r, o in PAPER_EXP2.items())
    console.print(f"[dim]Paper (GPT-4, real robots): {paper}[/]")
    print_run(report.result)


@bench_app.command("tasks")
def tasks_command(
    out: Annotated[Path, typer.Option("--out", metavar="JSONL", help="Write the task set here (JSONL).",
                                      dir_okay=False)],
    seed: Annotated[int, seed_option("of the task set")] = 0,
    scenario: ScenarioOpt = DEFAULT_SCENARIO,
) -> None:
    """Write Experiment 1's task set for a seed, to fix, share and rerun it (--tasks FILE)."""
    from onsite.bench.taskio import write_tasks
    from onsite.bench.tasks import generate_tasks
    from onsite.scenario import load_scenario

    sc = load_scenario(scenario)
    items = generate_tasks(sc, seed)
    try:
        write_tasks(items, out)
    except OSError as err:
        raise UsageError(f"--out {out}: cannot write ({err.strerror or err}); give a writable "
                         "file path") from err
    _stderr().print(f"wrote {len(items)} tasks (scenario {sc.name}, seed {seed}) to {out}")
