"""`onsite fleet up|down|status|world`: a simulated fleet of robot processes on this machine."""

from __future__ import annotations

import asyncio
import json
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from onsite.cli.app import DEFAULT_SCENARIO, FaultOpt, JsonFlag, KnowledgeOpt, ScenarioOpt, app, seed_option
from onsite.cli.robot import (
    ConnectOpt,
    FleetNameOpt,
    ListenOpt,
    TimeScaleOpt,
    ZenohConfigOpt,
    endpoints,
)
from onsite.errors import UsageError
from onsite.fleet.session import DEFAULT_ENDPOINT, check_endpoint, check_name

if TYPE_CHECKING:
    from onsite.fleet.coordinator import Watch
    from onsite.fleet.discovery import RobotRow
    from onsite.pipeline import RunResult
    from onsite.planning.planners.base import PlannerProtocol as Planner

fleet_app = typer.Typer(help="Start, stop and list a fleet of robot processes.", no_args_is_help=True)
app.add_typer(fleet_app, name="fleet")

EndpointOpt = Annotated[str, typer.Option("--endpoint", metavar="ENDPOINT",
                                          help="Where the world process listens (the fleet's hub).")]


@fleet_app.command("up")
def up_command(
    scenario: ScenarioOpt = DEFAULT_SCENARIO,
    fleet: FleetNameOpt = "default",
    endpoint: EndpointOpt = DEFAULT_ENDPOINT,
    time_scale: TimeScaleOpt = 1.0,
    knowledge: KnowledgeOpt = "learned",
    robots: Annotated[str | None, typer.Option("--robots", metavar="ID,ID,...", show_default=False,
                                               help="The robots to start (default: every robot).")]
    = None,
    seed: Annotated[int, seed_option("of the simulated world and of learning")] = 0,
    fault: FaultOpt = None,
) -> None:
    """Start the world process and one process per robot; returns when all are live."""
    from onsite.cli.render import console
    from onsite.fleet.launcher import fleet_up
    from onsite.knowledge_sets import resolve_knowledge
    from onsite.scenario import load_scenario

    check_name(fleet, "fleet name")
    sc = load_scenario(scenario)
    ids = [r.strip() for r in robots.split(",") if r.strip()] if robots else list(sc.robots)
    unknown = [r for r in ids if r not in sc.robots]
    if unknown:
        raise UsageError(f"--robots: unknown {', '.join(unknown)}; use ids of {', '.join(sc.robots)}")
    resolve_knowledge(knowledge, sc, seed=seed)  # learn once here; each robot reads the cache
    world_args = ["--seed", str(seed), *(a for f in fault or [] for a in ("--fault", f))]
    extra = ["--time-scale", str(time_scale), "--knowledge", knowledge, "--seed", str(seed)]
    state = fleet_up(scenario, ids, fleet, check_endpoint(endpoint), world_args, extra)
    for p in state.processes:
        console.print(f"{p.role}: pid {p.pid}, log {p.log}")
    connect = "" if endpoint == DEFAULT_ENDPOINT else f" --connect {endpoint}"
    name = "" if fleet == "default" else f" --fleet-name {fleet}"
    console.print(f"fleet {fleet} up on {endpoint}: run `onsite run \"...\" --fleet{connect}{name}`, "
                  f"stop with `onsite fleet down{'' if fleet == 'default' else f' --fleet {fleet}'}`")


@fleet_app.command("down")
def down_command(fleet: FleetNameOpt = "default") -> None:
    """Stop the processes `fleet up` started (by their PIDs)."""
    from onsite.cli.render import console
    from onsite.fleet.launcher import fleet_down

    stopped = fleet_down(fleet)
    console.print(f"fleet {fleet} down; stopped {', '.join(stopped) or 'nothing (already ended)'}")


@fleet_app.command("status")
def status_command(
    fleet: FleetNameOpt = "default",
    connect: ConnectOpt = None,
    zenoh_config: ZenohConfigOpt = None,
    as_json: JsonFlag = False,
) -> None:
    """List the live robots with their skills, places and current step."""
    from rich.table import Table

    from onsite.cli.render import console

    rows = asyncio.run(_status(fleet, connect, zenoh_config))
    if as_json:
        typer.echo(json.dumps([r.model_dump() for r in rows], indent=2))
        return
    table = Table(title=f"fleet {fleet}: {len(rows)} live robot(s)", title_justify="left")
    for col in ("robot", "backend", "pid", "step", "skills", "places"):
        table.add_column(col)
    for r in rows:
        table.add_row(r.robot, r.backend, str(r.pid), r.step, ", ".join(r.skills), ", ".join(r.places))
    console.print(table)


async def _status(fleet: str, connect: list[str] | None, config: Path | None) -> list[RobotRow]:
    from onsite.fleet.discovery import fleet_status
    from onsite.fleet.session import Bridge, close_session, open_session

    check_name(fleet, "fleet name")
    session = open_session(endpoints(connect, None, config))
    bridge = Bridge(session, asyncio.get_running_loop())
    try:
        return await fleet_status(bridge, fleet)
    finally:
        bridge.close()
        close_session(session)


@fleet_app.command("world")
def world_command(
    scenario: ScenarioOpt = DEFAULT_SCENARIO,
    fleet: FleetNameOpt = "default",
    listen: ListenOpt = None,
    connect: ConnectOpt = None,
    zenoh_config: ZenohConfigOpt = None,
    seed: Annotated[int, seed_option("of the simulated outcomes")] = 0,
    fault: FaultOpt = None,
) -> None:
    """Serve the simulated world (ground truth) that simulated robot processes act on."""
    from onsite.fleet.world import run_world
    from onsite.scenario import load_scenario
    from onsite.sim.faults import parse_fault

    check_name(fleet, "fleet name")
    sc = load_scenario(scenario)
    faults = [parse_fault(f, list(sc.robots)) for f in fault or []]
    where = endpoints(connect, listen or ([] if connect or zenoh_config else [DEFAULT_ENDPOINT]),
                      zenoh_config)
    asyncio.run(run_world(sc, where, fleet=fleet, seed=seed, faults=faults))


FleetFlag = Annotated[
    bool, typer.Option("--fleet", help="Run on the live robot processes of a fleet (see onsite fleet up).")
]
FleetNameRunOpt = Annotated[str, typer.Option(
    "--fleet-name", metavar="NAME", help="With --fleet: the fleet's name (it namespaces every key).")]
WaitRobotsOpt = Annotated[str | None, typer.Option(
    "--wait-robots", metavar="N|ID,ID,...", show_default=False,
    help="With --fleet: wait for N robots, or for these robot ids.")]
WaitTimeoutOpt = Annotated[float, typer.Option(
    "--wait-timeout", metavar="SECONDS", min=0, help="With --fleet: how long to wait for the robots.")]


def parse_wanted(spec: str | None) -> int | list[str] | None:
    """``--wait-robots``: a count (``3``) or robot ids (``robot1,robot2``)."""
    if spec is None:
        return None
    if spec.strip().isdigit():
        if int(spec) < 1:
            raise UsageError("--wait-robots: give a count >= 1 or robot ids, e.g. robot1,robot2")
        return int(spec)
    ids = [check_name(r.strip(), "robot id") for r in spec.split(",") if r.strip()]
    if not ids:
        raise UsageError("--wait-robots: give a count >= 1 or robot ids, e.g. robot1,robot2")
    return ids


def run_on_fleet(instruction: str, planner: Planner, *, connect: list[str] | None, fleet: str,
                 wait: str | None, wait_timeout: float, zenoh_config: Path | None,
                 as_json: bool = False, seed: int = 0, watch: Watch | None = None) -> RunResult:
    """``onsite run --fleet``: discover, plan from what the robots report, execute, print;
    returns the run (``watch`` is told the reported site and knowledge, see ``run_fleet``)."""
    from onsite.cli.render import print_run
    from onsite.fleet.coordinator import FleetOptions, run_fleet

    check_name(fleet, "fleet name")
    options = FleetOptions(endpoints=endpoints(connect, None, zenoh_config), fleet=fleet,
                           wait=parse_wanted(wait), wait_timeout=wait_timeout)
    result = run_fleet(instruction, planner, options, seed=seed, watch=watch)
    if as_json:
        typer.echo(result.model_dump_json(indent=2))
    else:
        print_run(result)
    return result
