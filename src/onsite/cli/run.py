"""`onsite run`, the built-in scenario list (``onsite scenarios``), `onsite knowledge show`."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from onsite.cli.app import (
    DEFAULT_KNOWLEDGE,
    DEFAULT_PLANNER,
    FaultOpt,
    JsonFlag,
    KnowledgeOpt,
    PlannerOpt,
    ScenarioOpt,
    app,
    knowledge_app,
    seed_option,
)
from onsite.cli.fleet import FleetFlag, FleetNameRunOpt, WaitRobotsOpt, WaitTimeoutOpt, run_on_fleet
from onsite.cli.options import (
    BaseUrlOption,
    ModelOption,
    NoCacheOption,
    TimeoutOption,
    TranscriptOption,
    instruction_text,
    model_from_options,
)
from onsite.cli.robot import ConnectOpt, ZenohConfigOpt
from onsite.cli.view import (
    FoxgloveFlag,
    FoxglovePortOpt,
    FoxgloveWaitOpt,
    HtmlOption,
    ObjectOption,
    RecordOption,
    check_object,
    export_run,
    fleet_run,
    live_options,
    serve_live,
)

__all__ = ["KnowledgeOpt", "ScenarioOpt", "SeedOpt"]
SeedOpt = Annotated[int, seed_option("for learning, allocation and the simulator")]
KnowledgeSeedOpt = Annotated[int, seed_option("the knowledge is learned with (for learned knowledge)")]


@app.command("run")
def run_command(
    instruction: Annotated[str, typer.Argument(help="What the user asks, in plain words.")],
    scenario: ScenarioOpt = "paper_house",
    knowledge: KnowledgeOpt = DEFAULT_KNOWLEDGE,
    planner: PlannerOpt = DEFAULT_PLANNER,
    seed: SeedOpt = 0,
    fault: FaultOpt = None,
    as_json: JsonFlag = False,
    model: ModelOption = None,
    base_url: BaseUrlOption = None,
    no_cache: NoCacheOption = False,
    transcript: TranscriptOption = None,
    timeout: TimeoutOption = None,
    fleet: FleetFlag = False,
    connect: ConnectOpt = None,
    fleet_name: FleetNameRunOpt = "default",
    wait_robots: WaitRobotsOpt = None,
    wait_timeout: WaitTimeoutOpt = 10.0,
    zenoh_config: ZenohConfigOpt = None,
    record: RecordOption = None,
    record_object: ObjectOption = None,
    html: HtmlOption = None,
    foxglove: FoxgloveFlag = False,
    foxglove_port: FoxglovePortOpt = None,
    foxglove_wait: FoxgloveWaitOpt = None,
    adapt: Annotated[bool | None, typer.Option(
        "--adapt/--no-adapt", help="Re-plan while running: hand-over, idle robots take queued "
        "work, Bayesian search, scouts' sightings (default: the planner's choice; on for optimal).")]
    = None,
    record_observations: Annotated[Path | None, typer.Option(
        "--record-observations", metavar="FILE", dir_okay=False,
        help="Append what each robot saw to FILE's per-robot logs (obs.jsonl -> obs.ROBOT.jsonl), "
             "for onsite learn --observations.")] = None,
) -> None:
    """Plan an instruction for the robots and run it on the simulated household (or a fleet)."""
    from onsite.cli.progress import WatchedPlanner, stages
    from onsite.cli.render import print_run
    from onsite.knowledge_sets import resolve_knowledge
    from onsite.pipeline import run_simulated
    from onsite.planning.planners.registry import make_planner
    from onsite.scenario import load_scenario
    from onsite.sim.faults import parse_faults

    instruction = instruction_text(instruction)
    sc = load_scenario(scenario)
    faults = parse_faults(fault or [], sc)
    check_object(record_object, sc.site)
    if record_observations is not None:
        from onsite.experience import check_log_template

        check_log_template(record_observations)
    lm = model_from_options(model, base_url, no_cache, transcript, timeout)
    chosen = make_planner(planner, seed=seed, model=lm)
    live = live_options(foxglove, foxglove_port, foxglove_wait)
    if fleet:
        fleet_run(lambda p, watch: run_on_fleet(instruction, p, connect=connect, fleet=fleet_name,
                                                wait=wait_robots, wait_timeout=wait_timeout,
                                                zenoh_config=zenoh_config, as_json=as_json,
                                                seed=seed, watch=watch),
                  chosen, record=record, html=html, obj=record_object, live=live, seed=seed)
        return
    with stages() as show:
        show(f"loading knowledge {knowledge} (learned once per scenario and seed, then cached)")
        ks = resolve_knowledge(knowledge, sc, seed=seed)
        result = run_simulated(instruction, sc, ks, WatchedPlanner(chosen, show),
                               knowledge_name=knowledge, seed=seed, faults=faults, adapt=adapt)
    if record_observations is not None:
        from onsite.experience import append_observations

        append_observations(sc.site, result.robots, record_observations)
    if as_json:
        typer.echo(result.model_dump_json(indent=2))
    else:
        print_run(result)
    export_run(result, sc.site, ks, record=record, html=html, obj=record_object)
    if live is not None:
        serve_live(result, sc.site, ks, record_object, live)


def scenarios_command() -> None:
    """List the built-in scenarios."""
    from onsite.cli.render import console
    from onsite.scenario import builtin_scenarios, load_scenario

    for name in builtin_scenarios():
        sc = load_scenario(name)
        robots = ", ".join(f"{r.id}@{r.zone}" for r in sc.robots.values())
        console.print(f"[bold]{name}[/]: {sc.description} ({len(sc.rooms)} rooms, "
                      f"{len(sc.objects)} objects; robots {robots})")


@knowledge_app.command("show")
def knowledge_show(
    scenario: ScenarioOpt = "paper_house",
    knowledge: KnowledgeOpt = DEFAULT_KNOWLEDGE,
    seed: KnowledgeSeedOpt = 0,
) -> None:
    """Print each robot's object-presence table, like the paper's probability tables."""
    from onsite.cli.render import print_knowledge
    from onsite.knowledge_sets import resolve_knowledge
    from onsite.scenario import load_scenario

    sc = load_scenario(scenario)
    for k in resolve_knowledge(knowledge, sc, seed=seed).values():
        print_knowledge(k)
