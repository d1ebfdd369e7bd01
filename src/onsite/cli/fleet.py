"""`onsite fleet up|down|status|reset|router|world`: a fleet of robot processes on this machine;
and the options of `onsite run --fleet` (``FleetChoice``)."""

from __future__ import annotations

import asyncio
import json
from collections.abc import AsyncIterator, Mapping
from contextlib import asynccontextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from onsite.cli.app import FaultOpt, JsonFlag, ScenarioOpt, seed_option, sub_app
from onsite.cli.groups import MAX_SECONDS, OptionGroup, number_option
from onsite.cli.output import shown
from onsite.cli.robot import (
    ConnectOpt,
    FleetName,
    FleetNameOpt,
    LinksOpt,
    ListenOpt,
    TimeScaleOpt,
    ZenohConfigOpt,
    endpoints,
)
from onsite.errors import UsageError
from onsite.fleet.wire.session import DEFAULT_ENDPOINT, check_name, split_endpoints

if TYPE_CHECKING:
    from onsite.fleet.run.coordinator import Fleet
    from onsite.fleet.run.journal import Recorded
    from onsite.fleet.wire.discovery import RobotRow
    from onsite.fleet.wire.protocol import WorldState
    from onsite.fleet.wire.session import Bridge

fleet_app = sub_app("fleet", "Start, stop and list a fleet of robot processes.")

EndpointOpt = Annotated[str, typer.Option(
    "--endpoint", metavar="ENDPOINT[,ENDPOINT]",
    help="Where the fleet's router listens (E1,E2: one router each, for redundancy).")]
FleetKnowledgeOpt = Annotated[list[str] | None, typer.Option(
    "--knowledge", metavar="SET|ROBOT=FILE", show_default=False,
    help="learned (the default), learned:VISITS, paper_tables, or a knowledge file or folder: "
         "each robot is given its own part; ROBOT=FILE (repeatable) gives a robot its own file, "
         "which must hold its knowledge alone.")]
StartTimeoutOpt = Annotated[float | None, number_option(
    "--start-timeout", low=0, high=MAX_SECONDS, metavar="SECONDS", show_default=False,
    help="How long to wait for every process to be live (default 60 s + 1 s per robot).")]


@fleet_app.command("up")
def up_command(
    scenario: ScenarioOpt,
    fleet: FleetName,
    knowledge: FleetKnowledgeOpt = None,
    endpoint: EndpointOpt = DEFAULT_ENDPOINT,
    time_scale: TimeScaleOpt = 1.0,
    robots: Annotated[str | None, typer.Option("--robots", metavar="ID,ID,...", show_default=False,
                                               help="The robots to start (default: every robot).")]
    = None,
    seed: Annotated[int, seed_option("of the simulated world and of learning")] = 0,
    fault: FaultOpt = None,
    start_timeout: StartTimeoutOpt = None,
    secure: Annotated[bool, typer.Option(
        "--secure", help="Mutual TLS and the router's access control, with the fleet's keys "
        "(made when absent; see onsite fleet keys).")] = False,
    keys: Annotated[Path | None, typer.Option(
        "--keys", metavar="DIR", file_okay=False, show_default=False,
        help="With --secure: the keys folder (default: the fleet's own in the cache).")] = None,
    links: Annotated[str, typer.Option(
        "--links", metavar="auto|hub|direct",
        help="Link the fleet's processes through the router (hub) or to each other (direct: one "
             "hop a message, N^2 links); auto: direct for a plain fleet on loopback of at most "
             "16 robots.")] = "auto",
) -> None:
    """Start the router, the world and one process per robot; returns once all are live."""
    from onsite.cli.names import default_knowledge
    from onsite.cli.render import console
    from onsite.fleet.manage.knowledge_parts import is_set, knowledge_parts
    from onsite.fleet.manage.launcher import fleet_folder, fleet_links, fleet_up
    from onsite.fleet.security.secure import default_keys, make_keys, secure_endpoint
    from onsite.knowledge_sets import resolve_knowledge
    from onsite.scenario import load_scenario

    name = fleet.name
    sc = load_scenario(scenario)
    ids = robot_ids(robots, list(sc.robots))
    parts = knowledge_parts(knowledge or [], ids, fleet_folder(name) / "knowledge",
                            default_knowledge())
    for known in {k for k in parts.values() if is_set(k)}:
        resolve_knowledge(known, sc, seed=seed)  # checked and learned once here, before any start
    world_args = ["--seed", str(seed), *(a for f in fault or [] for a in ("--fault", f))]
    extra = ["--time-scale", str(time_scale), "--seed", str(seed)]
    if keys is not None and not secure:
        raise UsageError("--keys is for a secure fleet: add --secure", param="keys")
    where = secure_endpoint(endpoint) if secure else ",".join(split_endpoints([endpoint]))
    linked = fleet_links(links, where, secure, len(ids))
    folder = (keys or default_keys(name)) if secure else None
    if folder is not None:
        make_keys(folder, name, list(sc.robots), where)
    state = fleet_up(scenario, ids, name, where, world_args, extra, timeout=start_timeout,
                     keys=folder, own_args={r: ["--knowledge", k] for r, k in parts.items()},
                     links=linked)
    for p in state.processes:
        console.print(f"{p.role}: pid {p.pid}, log {p.log}")
    connect = "" if where == DEFAULT_ENDPOINT or secure else f" --connect {where}"
    named = "" if name == "default" else f" --fleet-name {name}"
    console.print(f"fleet {name} up on {where}: run `onsite run \"...\" --fleet{connect}{named}`, "
                  f"stop with `onsite fleet down{named}`")


def robot_ids(spec: str | None, known: list[str] | None) -> list[str]:
    """The robots ``--robots`` names (default: all known), each a robot of the scenario
    (``known`` None: any well-formed ids)."""
    ids = [check_name(r.strip(), "robot id", param="robots") for r in spec.split(",") if r.strip()
           ] if spec else list(known or [])
    if not ids:
        raise UsageError("--robots: give robot ids, e.g. robot1,robot2 (or --scenario)")
    if known is None:
        return ids
    unknown = [r for r in ids if r not in known]
    if unknown:
        raise UsageError(f"--robots: unknown {', '.join(unknown)}; use ids of {', '.join(known)}")
    return ids


@fleet_app.command("down")
def down_command(fleet: FleetName) -> None:
    """Stop the processes `fleet up` started (by their PIDs, start times and token); a PID that
    now names another process is left alone, and said."""
    from onsite.fleet.manage.launcher import stop_fleet

    down = stop_fleet(fleet.name)
    typer.echo(f"fleet {fleet.name} down; stopped {', '.join(down.stopped) or 'nothing (already ended)'}")
    if down.spared:
        typer.echo(down.spared_line())


@fleet_app.command("status")
def status_command(
    fleet: FleetName,
    connect: ConnectOpt = None,
    zenoh_config: ZenohConfigOpt = None,
    as_json: JsonFlag = False,
) -> None:
    """List the live robots: incarnation, room, holding, current call, skills and places."""
    from rich.table import Table

    from onsite.cli.render import console
    from onsite.fleet.manage.local import local_links

    rows = asyncio.run(_status(fleet.name, connect, zenoh_config))
    if as_json:
        typer.echo(json.dumps([r.model_dump() for r in rows], indent=2))
        return
    linked = not connect and zenoh_config is None and local_links(fleet.name) == "direct"
    how = ", linked directly" if linked else ""
    table = Table(title=f"fleet {fleet.name}: {len(rows)} live robot(s){how}", title_justify="left")
    cols = ("robot", "incarnation", "room", "holding", "call", "backend", "pid", "skills", "places")
    for col in cols:
        table.add_column(col)
    for r in rows:
        cells = (r.robot, r.incarnation, r.room, r.holding, r.step, r.backend, str(r.pid),
                 ", ".join(r.skills), ", ".join(r.places))
        table.add_row(*(shown(c) for c in cells))  # what robots answered: escaped
    console.print(table)


async def _status(fleet: str, connect: list[str] | None, config: Path | None) -> list[RobotRow]:
    from onsite.fleet.wire.discovery import fleet_status

    async with _bridge(fleet, connect, config) as bridge:
        return await fleet_status(bridge, fleet)


@asynccontextmanager
async def _bridge(fleet: str, connect: list[str] | None, config: Path | None) -> AsyncIterator[Bridge]:
    """A bridge on a session to the fleet (its own endpoint when none is given), closed after."""
    from onsite.fleet.manage.local import local_endpoints
    from onsite.fleet.wire.session import Bridge, close_session, open_session

    session = open_session(local_endpoints(fleet, connect, config, linked=False)[0])
    bridge = Bridge(session, asyncio.get_running_loop())
    try:
        yield bridge
    finally:
        bridge.close()
        close_session(session)


@fleet_app.command("reset")
def reset_command(
    fleet: FleetName,
    connect: ConnectOpt = None,
    zenoh_config: ZenohConfigOpt = None,
) -> None:
    """Put a simulated fleet's world back to its start (objects in their rooms, robots at start)."""
    from onsite.cli.render import console

    state = asyncio.run(_reset(fleet.name, connect, zenoh_config))
    console.print(f"fleet {fleet.name}: world reset, {len(state.location)} objects back in their "
                  f"rooms, {len(state.delivered)} delivered")


async def _reset(fleet: str, connect: list[str] | None, config: Path | None) -> WorldState:
    from onsite.fleet.security.owner import reset_world

    async with _bridge(fleet, connect, config) as bridge:
        state = await reset_world(bridge, fleet)
    if state is None:
        raise UsageError(f"no simulated world answers on fleet {fleet} (a fleet of real robots has "
                         "no world to reset; check --fleet-name and the endpoint)")
    return state


@fleet_app.command("router")
def router_command(
    listen: ListenOpt = None,
    connect: Annotated[list[str] | None, typer.Option(
        "--connect", metavar="ENDPOINT", show_default=False,
        help="Other routers to connect to, forming a mesh (repeatable or E1,E2).")] = None,
    zenoh_config: ZenohConfigOpt = None,
) -> None:
    """Run the fleet's Zenoh router: the hub every other process connects to."""
    from onsite.fleet.manage.router import router_endpoints, run_router

    where = router_endpoints(split_endpoints(listen), split_endpoints(connect), zenoh_config)
    asyncio.run(run_router(where))


@fleet_app.command("world")
def world_command(
    scenario: ScenarioOpt,
    fleet: FleetName,
    listen: ListenOpt = None,
    connect: ConnectOpt = None,
    zenoh_config: ZenohConfigOpt = None,
    links: LinksOpt = "hub",
    seed: Annotated[int, seed_option("of the simulated outcomes")] = 0,
    fault: FaultOpt = None,
) -> None:
    """Serve the simulated world (ground truth) that simulated robot processes act on."""
    from onsite.fleet.world.world_process import run_world
    from onsite.scenario import load_scenario
    from onsite.sim.faults import parse_fault

    name = fleet.name
    sc = load_scenario(scenario)
    faults = [parse_fault(f, list(sc.robots)) for f in fault or []]
    where = endpoints(connect, listen or ([] if connect or zenoh_config else [DEFAULT_ENDPOINT]),
                      zenoh_config, links)
    asyncio.run(run_world(sc, where, fleet=name, seed=seed, faults=faults))


@dataclass(frozen=True)
class FleetChoice(OptionGroup):
    """``onsite run --fleet``: which fleet, where, and which robots to wait for."""

    fleet: Annotated[bool, typer.Option(
        "--fleet", help="Run on the live robot processes of a fleet (see onsite fleet up).")] = False
    fleet_name: FleetNameOpt = "default"
    connect: ConnectOpt = None
    wait_robots: Annotated[str | None, typer.Option(
        "--wait-robots", metavar="N|ID,ID,...", show_default=False,
        help="With --fleet: wait for N robots, or for these robot ids.")] = None
    wait_timeout: Annotated[float, number_option(
        "--wait-timeout", low=0, high=MAX_SECONDS, metavar="SECONDS",
        help="With --fleet: how long to wait for the robots.")
    ] = 10.0
    zenoh_config: ZenohConfigOpt = None

    def provider(self, fresh: bool = False,
                 replay: Mapping[str, list[Recorded]] | None = None) -> Fleet:
        """The fleet to run on: where the options say, else as its state file here says."""
        from onsite.fleet.run.coordinator import Fleet

        name = check_name(self.fleet_name, "fleet name")
        return Fleet.local(name, connect=self.connect, zenoh_config=self.zenoh_config,
                           wait=parse_wanted(self.wait_robots), wait_timeout=self.wait_timeout,
                           fresh=fresh, replay=replay)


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
