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
    from onsite.fleet.coordinator import Watch
    from onsite.knowledge import KnowledgeSet
    from onsite.pipeline import RunResult
    from onsite.planning.planners.base import PlannerProtocol as Planner
    from onsite.scenario import Scenario

SeedOpt = Annotated[int, seed_option("for learning, allocation and the simulator")]
AdaptOpt = Annotated[bool | None, typer.Option(
    "--adapt/--no-adapt", help="Re-plan while running: hand-over, idle robots take queued work, "
    "Bayesian search, scouts' sightings (default: the planner's choice; on for optimal).")]
ObservationsOpt = Annotated[Path | None, typer.Option(
    "--record-observations", metavar="FILE", dir_okay=False,
    help="Append what each robot saw to FILE's per-robot logs (obs.jsonl -> obs.ROBOT.jsonl), "
         "for onsite learn --observations.")]


@app.command("run")
def run_command(
    instruction: Annotated[str, typer.Argument(help="What the user asks, in plain words.")],
    scenario: ScenarioOpt,
    knowledge: KnowledgeOpt,
    planner: PlannerOpt,
    model: ModelChoice,
    fleet: FleetChoice,
    files: ExportChoice,
    live: LiveChoice,
    seed: SeedOpt = 0,
    fault: FaultOpt = None,
    as_json: JsonFlag = False,
    adapt: AdaptOpt = None,
    record_observations: ObservationsOpt = None,
) -> None:
    """Plan an instruction for the robots and run it on the simulated household (or a fleet)."""
    from onsite.cli.progress import WatchedPlanner, stages
    from onsite.experience import append_observations, check_log_template
    from onsite.pipeline import run_simulated
    from onsite.planning.planners.registry import make_planner
    from onsite.scenario import load_scenario
    from onsite.sim.faults import parse_faults

    instruction = instruction_text(instruction)
    sc = load_scenario(scenario)
    faults = parse_faults(fault or [], sc)
    files.check(sc.site)
    if record_observations is not None:
        check_log_template(record_observations)
    chosen = make_planner(planner, seed=seed, model=model.make())
    serve = live.options()
    if fleet.fleet:
        fleet_run(lambda p, watch: _on_fleet(instruction, p, fleet, seed, as_json, watch), chosen,
                  files=files, live=serve, seed=seed)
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


def _on_fleet(instruction: str, planner: Planner, fleet: FleetChoice, seed: int, as_json: bool,
              watch: Watch) -> RunResult:
    """Discover the fleet's robots, plan from what they report, execute on them, show the run."""
    from onsite.fleet.coordinator import run_fleet

    result = run_fleet(instruction, planner, fleet.options(), seed=seed, watch=watch)
    show_run(result, as_json)
    return result
