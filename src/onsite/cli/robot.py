"""`onsite robot serve`: one robot as its own process on a fleet (Zenoh is imported lazily)."""

from __future__ import annotations

import asyncio
from pathlib import Path
from typing import Annotated

import typer

from onsite.cli.app import app
from onsite.fleet.session import DEFAULT_ENDPOINT, Endpoints, check_endpoint

robot_app = typer.Typer(help="Run one robot as its own process on a fleet.", no_args_is_help=True)
app.add_typer(robot_app, name="robot")

FleetNameOpt = Annotated[str, typer.Option("--fleet", help="Fleet name: namespaces every key.")]
ConnectOpt = Annotated[
    list[str] | None,
    typer.Option("--connect", help=f"Zenoh endpoint to connect to (default {DEFAULT_ENDPOINT}).",
                 show_default=False),
]
ListenOpt = Annotated[
    list[str] | None,
    typer.Option("--listen", help="Zenoh endpoint to listen on (this process becomes the hub).",
                 show_default=False),
]
ZenohConfigOpt = Annotated[
    Path | None,
    typer.Option("--zenoh-config", help="Your Zenoh config file (TLS, access control, routers).",
                 dir_okay=False, show_default=False),
]
ScenarioOpt = Annotated[str, typer.Option("--scenario", help="Built-in scenario name or YAML path.")]


def endpoints(connect: list[str] | None, listen: list[str] | None, config: Path | None) -> Endpoints:
    """The endpoints the options name; with none at all, connect to the default on loopback."""
    conn = tuple(check_endpoint(e) for e in connect or [])
    lis = tuple(check_endpoint(e) for e in listen or [])
    if not conn and not lis and config is None:
        conn = (DEFAULT_ENDPOINT,)
    return Endpoints(connect=conn, listen=lis, config_file=config)


@robot_app.command("serve")
def serve_command(
    robot: Annotated[str, typer.Option("--robot", help="This robot's id (as in the scenario).")],
    scenario: ScenarioOpt = "paper_house",
    knowledge: Annotated[
        str | None,
        typer.Option("--knowledge", help="learned (default), paper_tables, or a knowledge JSON file.",
                     show_default=False),
    ] = None,
    observations: Annotated[
        Path | None,
        typer.Option("--observations", help="Learn this robot's knowledge from its JSONL log.",
                     dir_okay=False, show_default=False),
    ] = None,
    backend: Annotated[
        str | None,
        typer.Option("--backend", help="module:Class of your robot backend (default: the simulated "
                     "world process).", show_default=False),
    ] = None,
    time_scale: Annotated[
        float, typer.Option("--time-scale", help="Wall seconds per simulated second (simulated robots).")
    ] = 1.0,
    fleet: FleetNameOpt = "default",
    connect: ConnectOpt = None,
    listen: ListenOpt = None,
    zenoh_config: ZenohConfigOpt = None,
    seed: Annotated[int, typer.Option("--seed", help="Seed for learning.")] = 0,
) -> None:
    """Serve one robot: liveliness, knowledge and map queries, skill execution, step events."""
    from onsite.fleet.robot_process import RobotOptions, serve_robot

    options = RobotOptions(robot=robot, scenario=scenario,
                           endpoints=endpoints(connect, listen, zenoh_config), fleet=fleet,
                           knowledge=knowledge, observations=observations, backend=backend,
                           time_scale=time_scale, seed=seed)
    asyncio.run(serve_robot(options))
