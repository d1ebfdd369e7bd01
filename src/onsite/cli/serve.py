"""`onsite serve`: the household service (a task queue, a scheduler on a fleet, an HTTP API and a
page); with no fleet given it starts a simulated household fleet of its own and stops it at its end."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer

from onsite.cli.app import PlannerOpt, ScenarioOpt, app, seed_option
from onsite.cli.fleet import FleetChoice
from onsite.cli.groups import MAX_SECONDS, number_option
from onsite.cli.options import ModelChoice
from onsite.cli.robot import TimeScaleOpt

if TYPE_CHECKING:
    from onsite.service.server import Listen

SERVE_FLEET = "serve"
"""The name of the simulated fleet ``onsite serve`` starts when no fleet is given."""


@app.command("serve")
def serve_command(
    scenario: ScenarioOpt,
    planner: PlannerOpt,
    model: ModelChoice,
    fleet: FleetChoice,
    knowledge: Annotated[str, typer.Option(
        "--knowledge", metavar="SET",
        help="Without --fleet: the knowledge each simulated robot is given (learned, "
             "learned:VISITS or paper_tables).")] = "learned",
    time_scale: TimeScaleOpt = 1.0,
    host: Annotated[str, typer.Option(
        "--host", metavar="ADDRESS", help="Where the API listens (another address than "
        "127.0.0.1 needs --tls-cert and --tls-key).")] = "127.0.0.1",
    port: Annotated[int, typer.Option("--port", min=1, max=65535, metavar="PORT",
                                      help="The API's TCP port.")] = 8737,
    tls_cert: Annotated[Path | None, typer.Option(
        "--tls-cert", metavar="FILE", dir_okay=False, show_default=False,
        help="The API's TLS certificate (PEM).")] = None,
    tls_key: Annotated[Path | None, typer.Option(
        "--tls-key", metavar="FILE", dir_okay=False, show_default=False,
        help="The TLS certificate's private key (PEM).")] = None,
    data: Annotated[Path | None, typer.Option(
        "--data", metavar="DIR", file_okay=False, show_default=False,
        help="The service's folder: its task database, token and run journals (default: the "
             "cache's serve folder).")] = None,
    busy_timeout: Annotated[float, number_option(
        "--busy-timeout", low=0, high=MAX_SECONDS, metavar="SECONDS",
        help="How long a task waits for a robot still finishing a call of a run before this "
             "service's restart.")] = 30.0,
    record_observations: Annotated[Path | None, typer.Option(
        "--record-observations", metavar="FILE", dir_okay=False, show_default=False,
        help="Append what each task's robots saw to FILE's per-robot logs (obs.jsonl -> "
             "obs.ROBOT.jsonl), for onsite learn --observations.")] = None,
    seed: Annotated[int, seed_option("of the simulated world, of learning and of planning")] = 0,
) -> None:
    """Serve the household: take tasks over HTTP at any time, queue them, run them on the
    fleet's free robots, keep everything across restarts."""
    from onsite.errors import UsageError
    from onsite.extras import require
    from onsite.service.lock import DataLock
    from onsite.service.server import Listen
    from onsite.service.token import default_data

    require("fastapi", "service", "onsite serve")
    require("uvicorn", "service", "onsite serve")
    listen = Listen(host, port, tls_cert, tls_key).check()
    if fleet.wait_robots is not None:
        raise UsageError("--wait-robots: the service takes the fleet's live robots for each task",
                         param="wait_robots")
    if not fleet.fleet and (fleet.connect or fleet.zenoh_config is not None):
        raise UsageError("--connect and --zenoh-config name a fleet's router: add --fleet")
    if record_observations is not None:
        from onsite.experience import check_log_template

        check_log_template(record_observations)
    folder = data or default_data()
    lock = DataLock(folder)
    try:
        _serve(folder, planner, model, fleet, scenario, knowledge, time_scale, listen,
               {"busy_timeout": busy_timeout, "observations": record_observations}, seed)
    finally:
        lock.release()


def _serve(folder: Path, planner: str, model: ModelChoice, fleet: FleetChoice, scenario: str,
           knowledge: str, time_scale: float, listen: Listen, settings: dict[str, Any],
           seed: int) -> None:
    """The service on ``folder``'s task database, on the fleet given or on one of its own."""
    from dataclasses import replace

    from onsite.service.household import given_fleet, own_fleet
    from onsite.service.planning import Planners
    from onsite.service.server import open_store, serve

    store = open_store(folder)
    try:
        planners = Planners(Planners(planner).check(planner), model.make(), seed)
        if fleet.fleet:
            household = given_fleet(fleet.fleet_name, fleet.connect, fleet.zenoh_config,
                                    fleet.wait_timeout)
        else:
            name = SERVE_FLEET if fleet.fleet_name == "default" else fleet.fleet_name
            typer.echo(f"starting (or taking over) the simulated fleet {name} at time scale "
                       f"{time_scale:g}", err=True)
            household = own_fleet(name, scenario, knowledge, time_scale, seed)
        household = replace(household, **settings)
        try:
            serve(store, household, planners, listen, folder, typer.echo)
        finally:
            household.stop()
    finally:
        store.close()
