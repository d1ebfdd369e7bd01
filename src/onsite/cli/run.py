"""`onsite run`, `onsite scenarios`, `onsite knowledge show`."""

from __future__ import annotations

from typing import Annotated

import typer

from onsite.cli.app import app, knowledge_app
from onsite.cli.fleet import FleetFlag, FleetNameRunOpt, WaitRobotsOpt, WaitTimeoutOpt, run_on_fleet
from onsite.cli.options import (
    BaseUrlOption,
    ModelOption,
    NoCacheOption,
    TranscriptOption,
    model_from_options,
)
from onsite.cli.render import console, print_knowledge, print_run
from onsite.cli.robot import ConnectOpt, ZenohConfigOpt
from onsite.cli.view import HtmlOption, ObjectOption, RecordOption, check_object, export_run
from onsite.errors import UsageError
from onsite.knowledge_sets import DEFAULT_KNOWLEDGE, resolve_knowledge
from onsite.pipeline import run_instruction
from onsite.planning.planners import DEFAULT_PLANNER, PLANNERS, make_planner
from onsite.scenario import builtin_scenarios, load_scenario
from onsite.sim.faults import FAULT_FORMS, parse_fault

ScenarioOpt = Annotated[str, typer.Option("--scenario", help="Built-in scenario name or YAML path.")]
KnowledgeOpt = Annotated[
    str, typer.Option("--knowledge", help="learned, paper_tables, or a knowledge JSON file/folder.")
]
SeedOpt = Annotated[int, typer.Option("--seed", help="Seed for learning, allocation and the simulator.")]


@app.command("run")
def run_command(
    instruction: Annotated[str, typer.Argument(help="What the user asks, in plain words.")],
    scenario: ScenarioOpt = "paper_house",
    knowledge: KnowledgeOpt = DEFAULT_KNOWLEDGE,
    planner: Annotated[str, typer.Option("--planner", help=f"One of: {', '.join(PLANNERS)}.")] = (
        DEFAULT_PLANNER
    ),
    seed: SeedOpt = 0,
    fault: Annotated[
        list[str] | None, typer.Option("--fault", help=f"Inject a fault: {FAULT_FORMS}.")
    ] = None,
    as_json: Annotated[bool, typer.Option("--json", help="Print one JSON object.")] = False,
    model: ModelOption = None,
    base_url: BaseUrlOption = None,
    no_cache: NoCacheOption = False,
    transcript: TranscriptOption = None,
    fleet: FleetFlag = False,
    connect: ConnectOpt = None,
    fleet_name: FleetNameRunOpt = "default",
    wait_robots: WaitRobotsOpt = None,
    wait_timeout: WaitTimeoutOpt = 10.0,
    zenoh_config: ZenohConfigOpt = None,
    record: RecordOption = None,
    record_object: ObjectOption = None,
    html: HtmlOption = None,
) -> None:
    """Plan an instruction for the robots and run it on the simulated household (or a fleet)."""
    if not instruction.strip():
        raise UsageError("the instruction is empty: say what the robots should do, in quotes")
    sc = load_scenario(scenario)
    faults = [parse_fault(f, list(sc.robots)) for f in fault or []]
    check_object(record_object, sc.site)
    lm = model_from_options(model, base_url, no_cache, transcript)
    chosen = make_planner(planner, seed=seed, model=lm)
    if fleet and (record or html):
        raise UsageError("--record and --html do not work with --fleet yet: save the run with --json, then "
                         "onsite view RUN.json --html run.html --scenario S --knowledge K")
    if fleet:
        run_on_fleet(instruction, chosen, connect=connect, fleet=fleet_name, wait=wait_robots,
                     wait_timeout=wait_timeout, zenoh_config=zenoh_config, as_json=as_json, seed=seed)
        return
    ks = resolve_knowledge(knowledge, sc, seed=seed)
    result = run_instruction(instruction, sc, ks, chosen, knowledge_name=knowledge, seed=seed,
                             faults=faults)
    if as_json:
        typer.echo(result.model_dump_json(indent=2))
    else:
        print_run(result)
    export_run(result, sc.site, ks, record=record, html=html, obj=record_object)


@app.command("scenarios")
def scenarios_command() -> None:
    """List the built-in scenarios."""
    for name in builtin_scenarios():
        sc = load_scenario(name)
        robots = ", ".join(f"{r.id}@{r.zone}" for r in sc.robots.values())
        console.print(f"[bold]{name}[/]: {sc.description} ({len(sc.rooms)} rooms, "
                      f"{len(sc.objects)} objects; robots {robots})")


@knowledge_app.command("show")
def knowledge_show(
    scenario: ScenarioOpt = "paper_house",
    knowledge: KnowledgeOpt = DEFAULT_KNOWLEDGE,
    seed: SeedOpt = 0,
) -> None:
    """Print each robot's object-presence table, like the paper's probability tables."""
    sc = load_scenario(scenario)
    for k in resolve_knowledge(knowledge, sc, seed=seed).values():
        print_knowledge(k)
