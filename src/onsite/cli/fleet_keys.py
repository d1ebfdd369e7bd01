"""`onsite fleet keys`: a secure fleet's CA, certificates and Zenoh configs (mutual TLS + ACL);
and the keys ``fleet up --secure`` uses (made when absent)."""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer

from onsite.cli.fleet import EndpointOpt, fleet_app, robot_ids
from onsite.cli.robot import FleetName
from onsite.fleet.security.secure import make_keys, secure_endpoint
from onsite.fleet.wire.session import DEFAULT_ENDPOINT

HostOpt = Annotated[list[str] | None, typer.Option(
    "--host", metavar="NAME|ADDRESS", show_default=False,
    help="Another name or address the router is reached by, for its certificate (repeatable).")]


@fleet_app.command("keys")
def keys_command(
    fleet: FleetName,
    out: Annotated[Path, typer.Option("--out", metavar="DIR", file_okay=False,
                                      help="The folder to write the keys and configs in.")],
    robots: Annotated[str | None, typer.Option(
        "--robots", metavar="ID,ID,...", show_default=False,
        help="The fleet's robots (default: every robot of --scenario).")] = None,
    scenario: Annotated[str | None, typer.Option(
        "--scenario", metavar="NAME|PATH", show_default=False,
        help="Take the robots from this scenario.")] = None,
    endpoint: EndpointOpt = DEFAULT_ENDPOINT,
    host: HostOpt = None,
) -> None:
    """Make a secure fleet's CA, one certificate per process and their Zenoh configs."""
    from onsite.cli.names import default_scenario
    from onsite.cli.render import console
    from onsite.scenario import load_scenario

    known = None if robots and scenario is None else list(load_scenario(
        scenario or default_scenario()).robots)
    ids = robot_ids(robots, known)
    written = make_keys(out, fleet.name, ids, endpoint, host)
    where = secure_endpoint(endpoint)
    console.print(f"fleet {fleet.name}: CA, certificates and Zenoh configs in {out} "
                  f"(router on {where}; keys 0600; keep ca.key on this machine)")
    for name, path in written.items():
        console.print(f"  {name}: {path}")
    console.print("start each process with --zenoh-config and its own file, e.g. `onsite robot serve "
                  f"--robot {ids[0]} --zenoh-config {written['robot-' + ids[0]]}`" if ids else "")
