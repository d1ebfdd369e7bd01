"""`onsite bench exp2`: "Get ready for a field trip." on the RoboCup-style arena, end to end."""

from __future__ import annotations

from typing import TYPE_CHECKING, Annotated

import typer

from onsite.cli import names, output
from onsite.cli.app import FaultOpt, JsonFlag, KnowledgeOpt, PlannerOpt, scenario_option, seed_option
from onsite.cli.bench_options import OutJsonOpt, bench_app, planner_list
from onsite.cli.options import ModelChoice, instruction_text
from onsite.cli.view_options import ExportChoice

if TYPE_CHECKING:
    from onsite.bench.exp2 import Exp2Report

Exp2ScenarioOpt = Annotated[str, scenario_option(names.exp2_scenario)]
InstructionOpt = Annotated[str, typer.Option(
    "--instruction", metavar="TEXT", default_factory=names.exp2_instruction,
    help="Override the instruction.")]


@bench_app.command("exp2")
def exp2_command(
    model: ModelChoice,
    planner: PlannerOpt,
    instruction: InstructionOpt,
    knowledge: KnowledgeOpt,
    scenario: Exp2ScenarioOpt,
    files: ExportChoice,
    seed: Annotated[int, seed_option("for learning, the planner and the simulator")] = 0,
    fault: FaultOpt = None,
    as_json: JsonFlag = False,
    out: OutJsonOpt = None,
) -> None:
    """Experiment 2: "Get ready for a field trip." on the RoboCup-style arena, end to end."""
    from onsite import __version__
    from onsite.bench.exp2 import run_exp2
    from onsite.bench.planners import build_planner
    from onsite.cli.progress import stages
    from onsite.cli.run import load_knowledge
    from onsite.cli.view import export_run
    from onsite.errors import UsageError
    from onsite.runs import RunHooks
    from onsite.scenario import load_scenario
    from onsite.sim.faults import parse_faults

    if not instruction.strip():
        raise UsageError("the instruction is empty: give one or leave it out", param="instruction")
    instruction = instruction_text(instruction)
    name = planner_list(planner)[0]
    sc = load_scenario(scenario)
    files.check(sc.site)
    faults = parse_faults(fault or [], sc)
    lm = model.for_planners([name], always=model.model is not None)
    chosen = build_planner(name, seed, lm, optional_model=True)
    config = {"knowledge": knowledge, "model": lm.name if lm else None, "onsite": __version__}
    with stages(output.err_console()) as show:
        ks = load_knowledge(knowledge, sc, seed, show)
        report = run_exp2(sc, ks, chosen, instruction=instruction, seed=seed, faults=faults,
                          config=config, hooks=RunHooks(stage=show))
    if not as_json:
        _print_exp2(report)
    output.write_json(out, report.model_dump(mode="json"), stdout=as_json)
    export_run(report.result, sc.site, ks, files)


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
