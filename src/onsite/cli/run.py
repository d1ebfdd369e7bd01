"""`onsite run`: plan an instruction and run it, on the simulated household or on a fleet."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from onsite.cli.app import FaultOpt, JsonFlag, KnowledgeOpt, PlannerOpt, ScenarioOpt, app, seed_option
from onsite.cli.fleet import FleetChoice
from onsite.cli.options import ModelChoice, instruction_text
from onsite.cli.view import export_run, serve_live, watching
from onsite.cli.view_options import ExportChoice, LiveChoice, LiveOptions

if TYPE_CHECKING:
    from onsite.cli.progress import Show
    from onsite.knowledge import KnowledgeSet
    from onsite.runs import RunResult, RunSpec
    from onsite.scenario import Scenario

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
DeliverToOpt = Annotated[str | None, typer.Option(
    "--deliver-to", "--to", metavar="PLACE", show_default=False,
    help="Where the robots bring what they find, for robots whose area names no delivery place "
         "(robots defined by their own knowledge); or say it in the request (\"... to the "
         "office\").")]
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
    deliver_to: DeliverToOpt = None,
) -> None:
    """Plan an instruction for the robots and run it on the simulated household (or a fleet)."""
    from onsite.errors import UsageError
    from onsite.experience import check_log_template
    from onsite.planning.planners.registry import make_planner
    from onsite.runs import run_spec
    from onsite.scenario import load_scenario
    from onsite.sim.faults import parse_faults

    if instruction is None and resume is None:
        raise UsageError("Missing argument 'INSTRUCTION': say what the robots should do, in "
                         "quotes (or continue a fleet run with --resume RUN --fleet)")
    if (fresh or resume or journal) and not fleet.fleet:
        raise UsageError("--fresh, --resume and --journal apply to a fleet run: add --fleet")
    sc = load_scenario(scenario)
    files.check(sc.site)
    if record_observations is not None:
        check_log_template(record_observations, sc.robots)
    settings = {"planner": make_planner(planner, seed=seed, model=model.make()), "adapt": adapt,
                "seed": seed, "faults": tuple(parse_faults(fault or [], sc)),
                "record_observations": record_observations, "deliver_to": deliver_to}
    text = instruction_text(instruction) if instruction is not None else ""
    if fleet.fleet:
        _run_on_fleet(text, settings, fleet, fresh=fresh, resume=resume, journal=journal,
                      files=files, live=live.options(), as_json=as_json)
        return
    spec = run_spec(instruction=text, knowledge_name=knowledge, **settings)
    _run_simulated(spec, sc, knowledge, files, live.options(), as_json)


def _run_simulated(spec: RunSpec, sc: Scenario, knowledge: str, files: ExportChoice,
                   serve: LiveOptions | None, as_json: bool) -> None:
    """The run on the simulated household in this process, shown, exported, served live."""
    import asyncio

    from onsite.cli.progress import stages
    from onsite.runs import RunHooks, SimulatedRobots, run

    with stages() as show:
        ks = load_knowledge(knowledge, sc, spec.seed, show)
        result = asyncio.run(run(spec, SimulatedRobots(sc, ks), RunHooks(stage=show)))
    show_run(result, as_json)
    export_run(result, sc.site, ks, files)
    if serve is not None:
        serve_live(result, sc.site, ks, files, serve)
    end_as(result)


def _run_on_fleet(text: str, settings: dict[str, Any], fleet: FleetChoice, *, fresh: bool,
                  resume: str | None, journal: Path | None, files: ExportChoice,
                  live: LiveOptions | None, as_json: bool) -> None:
    """The run on the fleet's live robots (resumed from its journal), followed live when asked;
    SIGINT or SIGTERM ends it with its partial result (exit 130)."""
    import asyncio

    from onsite.execution.stop import Interrupts, Stop
    from onsite.fleet.run.journal import journal_path, read_journal
    from onsite.runs import RunHooks, run, run_spec

    record = read_journal(journal_path(resume)) if resume else None
    spec = run_spec(instruction=text or (record.instruction if record else ""),
                    given=record.given() if record else None,
                    journal=journal or (journal_path(resume) if resume else None), **settings)
    provider = fleet.provider(fresh, record.calls if record else None)

    async def interruptible(hooks: RunHooks) -> RunResult:
        with Interrupts(hooks.stop or Stop()):
            return await run(spec, provider, hooks)

    with watching(files, live, spec.seed) as watch:
        hooks = RunHooks(robots=watch, plan=watch.planned, stop=Stop())
        result = asyncio.run(interruptible(hooks))
        watch.finish(result)
        show_run(result, as_json)
    if result.interrupted:
        typer.echo("interrupted: partial result above; continue it with onsite run --resume RUN "
                   "--fleet (the run's journal is in its notes)", err=True)
    end_as(result)


def end_as(result: RunResult) -> None:
    """The run's exit code: 0 when every object asked for was delivered, 1 when some or all were
    not (or nothing known was asked for), 130 when it was interrupted."""
    from onsite.runs import RunStatus

    code = {RunStatus.SUCCEEDED: 0, RunStatus.INTERRUPTED: 130}.get(result.run_status, 1)
    if code:
        raise typer.Exit(code)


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
