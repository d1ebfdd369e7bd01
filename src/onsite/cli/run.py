"""`onsite run`: plan an instruction and run it, on the simulated household or on a fleet."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from onsite.cli.app import FaultOpt, JsonFlag, KnowledgeOpt, PlannerOpt, ScenarioOpt, app, seed_option
from onsite.cli.fleet import FleetChoice
from onsite.cli.options import ModelChoice, instruction_text
from onsite.cli.view import export_run, fleet_run, serve_live
from onsite.cli.view_options import ExportChoice, LiveChoice

if TYPE_CHECKING:
    from onsite.cli.progress import Show
    from onsite.fleet.coordinator import FleetOptions
    from onsite.knowledge import KnowledgeSet
    from onsite.pipeline import RunResult
    from onsite.planning.planners.base import PlannerProtocol as Planner
    from onsite.scenario import Scenario
    from onsite.viz.watch import FleetWatch

SeedOpt = Annotated[int, seed_option("for learning, allocation and the simulator")]
AdaptOpt = Annotated[bool | None, typer.Option(
    "--adapt/--no-adapt", help="Re-plan while running: hand-over, idle robots take queued work, "
    "Bayesian search, scouts' sightings (default: the planner's choice; on for optimal).")]
FreshOpt = Annotated[bool, typer.Option(
    "--fresh", help="With --fleet: put the simulated world back to its start first.")]
ResumeOpt = Annotated[str | None, typer.Option(
    "--resume", metavar="RUN", show_default=False,
    help="With --fleet: continue the journaled run RUN (its id, or its journal file) after a "
         "crash or an interrupt; its completed skills are not run again.")]
JournalOpt = Annotated[Path | None, typer.Option(
    "--journal", metavar="FILE", dir_okay=False, show_default=False,
    help="With --fleet: journal the run (plan, calls, outcomes) to FILE (JSONL; default: a "
         "new file in the cache's runs folder).")]
ObservationsOpt = Annotated[Path | None, typer.Option(
    "--record-observations", metavar="FILE", dir_okay=False,
    help="Append what each robot saw to FILE's per-robot logs (obs.jsonl -> obs.ROBOT.jsonl), "
         "for onsite learn --observations.")]


@app.command("run")
def run_command(
    scenario: ScenarioOpt,
    knowledge: KnowledgeOpt,
    planner: PlannerOpt,
    model: ModelChoice,
    fleet: FleetChoice,
    files: ExportChoice,
    live: LiveChoice,
    instruction: Annotated[str | None, typer.Argument(
        help="What the user asks, in plain words (with --resume: the journaled one).",
        show_default=False)] = None,
    seed: SeedOpt = 0,
    fault: FaultOpt = None,
    as_json: JsonFlag = False,
    adapt: AdaptOpt = None,
    record_observations: ObservationsOpt = None,
    fresh: FreshOpt = False,
    resume: ResumeOpt = None,
    journal: JournalOpt = None,
) -> None:
    """Plan an instruction for the robots and run it on the simulated household (or a fleet)."""
    from onsite.cli.progress import WatchedPlanner, stages
    from onsite.errors import UsageError
    from onsite.experience import append_observations, check_log_template
    from onsite.pipeline import run_simulated
    from onsite.planning.planners.registry import make_planner
    from onsite.scenario import load_scenario
    from onsite.sim.faults import parse_faults

    if instruction is None and resume is None:
        raise UsageError("Missing argument 'INSTRUCTION': say what the robots should do, in "
                         "quotes (or continue a fleet run with --resume RUN --fleet)")
    if (fresh or resume or journal) and not fleet.fleet:
        raise UsageError("--fresh, --resume and --journal apply to a fleet run: add --fleet")
    instruction = instruction_text(instruction) if instruction is not None else ""
    sc = load_scenario(scenario)
    faults = parse_faults(fault or [], sc)
    files.check(sc.site)
    if record_observations is not None:
        check_log_template(record_observations)
    chosen = make_planner(planner, seed=seed, model=model.make())
    serve = live.options()
    if fleet.fleet:
        from dataclasses import replace

        options = replace(fleet.options(), fresh=fresh, resume=resume, signals=True,
                          journal=str(journal) if journal is not None else None)
        result = fleet_run(lambda p, watch: _on_fleet(instruction, p, options, seed, as_json, watch),
                           chosen, files=files, live=serve, seed=seed)
        _exit_if_interrupted(result)
        return
    with stages() as show:
        ks = load_knowledge(knowledge, sc, seed, show)
        result = run_simulated(instruction, sc, ks, WatchedPlanner(chosen, show),
                               knowledge_name=knowledge, seed=seed, faults=faults, adapt=adapt)
    if record_observations is not None:
        append_observations(sc.site, result.robots, record_observations)
    show_run(result, as_json)
    export_run(result, sc.site, ks, files)
    if serve is not None:
        serve_live(result, sc.site, ks, files, serve)


def load_knowledge(spec: str, sc: Scenario, seed: int, show: Show) -> KnowledgeSet:
    """The robots' knowledge, saying so on the stage line (learning takes a while the first time)."""
    from onsite.knowledge_sets import resolve_knowledge

    show(f"loading knowledge {spec} (learned once per scenario and seed, then cached)")
    return resolve_knowledge(spec, sc, seed=seed)


def show_run(result: RunResult, as_json: bool) -> None:
    """The run as JSON on stdout, or as tables."""
    from onsite.cli.render import print_run

    if as_json:
        typer.echo(result.model_dump_json(indent=2))
    else:
        print_run(result)


def _on_fleet(instruction: str, planner: Planner, options: FleetOptions, seed: int, as_json: bool,
              watch: FleetWatch) -> RunResult:
    """Discover the fleet's robots, plan from what they report, execute on them, show the run."""
    from onsite.fleet.coordinator import run_fleet

    result = run_fleet(instruction, planner, options, seed=seed, watch=watch, on_plan=watch.planned)
    show_run(result, as_json)
    return result


def _exit_if_interrupted(result: RunResult) -> None:
    """An interrupted fleet run (its partial result printed) exits 130, as a shell expects."""
    from onsite.fleet.run_control import is_interrupted

    if is_interrupted(result):
        typer.echo("interrupted: partial result above; continue it with onsite run --resume RUN "
                   "--fleet (the run's journal is in its notes)", err=True)
        raise typer.Exit(130)
