"""`onsite robot serve`: one robot as its own process on a fleet (Zenoh is imported lazily);
and the options every fleet command shares: the fleet's name and the Zenoh endpoints."""

from __future__ import annotations

import asyncio
from dataclasses import dataclass
from functools import cached_property
from pathlib import Path
from typing import Annotated

import typer

from onsite.cli.app import seed_option, sub_app
from onsite.cli.bag_options import NO_BAG, BagLog
from onsite.cli.groups import OptionGroup, number_option
from onsite.cli.output import note
from onsite.errors import UsageError
from onsite.fleet.robot.robot_backends import SETUP_TIMEOUT
from onsite.fleet.wire.session import DEFAULT_ENDPOINT, Endpoints, Links, check_name, split_endpoints
from onsite.limits import MAX_DURATION, MAX_TIME_SCALE

robot_app = sub_app("robot", "Run one robot as its own process on a fleet.")

FleetNameOpt = Annotated[str, typer.Option(
    "--fleet-name", metavar="NAME", help="The fleet's name: it namespaces every key.")]
ConnectOpt = Annotated[list[str] | None, typer.Option(
    "--connect", metavar="ENDPOINT", show_default=False,
    help=f"Zenoh endpoint(s) to connect to (repeatable or E1,E2; default {DEFAULT_ENDPOINT}).")]
ListenOpt = Annotated[list[str] | None, typer.Option(
    "--listen", metavar="ENDPOINT", show_default=False,
    help="Zenoh endpoint to listen on: this process becomes the hub the others connect to.")]
ZenohConfigOpt = Annotated[Path | None, typer.Option(
    "--zenoh-config", metavar="FILE", dir_okay=False, show_default=False,
    help="Your own Zenoh configuration file (TLS, access control, routers).")]
LinksOpt = Annotated[str, typer.Option(
    "--links", metavar="hub|direct",
    help="Reach the fleet's other processes through its router (hub), or link to each directly "
         "(direct: Zenoh's peer mode; every process must reach every other, no --zenoh-config).")]
TimeScaleOpt = Annotated[float, number_option(
    "--time-scale", low=1e-9, high=MAX_TIME_SCALE, metavar="X",
    help="Wall seconds per simulated second (simulated robots).")]


@dataclass(frozen=True)
class FleetName(OptionGroup):
    """``--fleet-name NAME`` (``--fleet NAME``, its old spelling, still works, hidden)."""

    fleet_name: FleetNameOpt = "default"
    fleet: Annotated[str | None, typer.Option("--fleet", metavar="NAME", hidden=True)] = None

    @cached_property
    def name(self) -> str:
        """The fleet's name, checked (the old spelling noted once)."""
        if self.fleet is not None:
            note("note: --fleet NAME is now --fleet-name NAME")
        return check_name(self.fleet or self.fleet_name, "fleet name")


def endpoints(connect: list[str] | None, listen: list[str] | None, config: Path | None,
              links: str = "hub") -> Endpoints:
    """The endpoints the options name; with none at all, connect to the default on loopback."""
    conn, lis = split_endpoints(connect), split_endpoints(listen)
    if not conn and not lis and config is None:
        conn = (DEFAULT_ENDPOINT,)
    if links not in ("hub", "direct"):
        raise UsageError("use hub or direct", param="links")
    if links == "direct" and config is not None:
        raise UsageError("--links direct is for a plain fleet: a --zenoh-config file sets its own "
                         "mode", param="links")
    linked: Links = "direct" if links == "direct" else "hub"
    return Endpoints(connect=conn, listen=lis, config_file=config, links=linked)


@robot_app.command("serve")
def serve_command(
    robot: Annotated[str, typer.Option("--robot", metavar="ID", help="This robot's id.")],
    fleet: FleetName,
    scenario: Annotated[str | None, typer.Option(
        "--scenario", metavar="NAME|PATH", show_default=False,
        help="The simulated household this robot is part of (the simulated robot's default: "
             "paper_house). A robot on its own backend needs none: its places are the ones it "
             "was taught, from its knowledge.")] = None,
    knowledge: Annotated[str | None, typer.Option(
        "--knowledge", metavar="SET", show_default=False,
        help="A knowledge JSON file or folder; or, for the simulated robot only, learned (its "
             "default: learned from the scenario's simulated visits, i.e. its truth), "
             "learned:VISITS or paper_tables.")]
    = None,
    observations: Annotated[Path | None, typer.Option(
        "--observations", metavar="FILE", dir_okay=False, show_default=False,
        help="Learn this robot's knowledge at start from its own observation log (JSONL).")] = None,
    bag: BagLog = NO_BAG,
    backend: Annotated[str | None, typer.Option(
        "--backend", metavar="MODULE:CLASS", show_default=False,
        help="ros1 or ros2 (a ROS robot), or your robot backend class (default: a simulated body in"
             " the world process). Any backend but the simulated one needs --knowledge FILE,"
             " --observations or --bag.")] = None,
    ros_config: Annotated[Path | None, typer.Option(
        "--ros-config", metavar="FILE", dir_okay=False, show_default=False,
        help="The ROS robot's config (YAML): its navigation action (move_base or Nav2's "
             "navigate_to_pose), its skills' services or actions, place poses.")]
    = None,
    time_scale: TimeScaleOpt = 1.0,
    connect: ConnectOpt = None,
    listen: ListenOpt = None,
    zenoh_config: ZenohConfigOpt = None,
    links: LinksOpt = "hub",
    seed: Annotated[int, seed_option("for learning this robot's knowledge")] = 0,
    site: Annotated[Path | None, typer.Option(
        "--site", metavar="FILE", dir_okay=False, show_default=False,
        help="A site file of the home (rooms, zones, robots, labels; no object's room): this "
             "robot's part of it, its knowledge's places checked against its zone.")] = None,
    deliver_to: Annotated[str | None, typer.Option(
        "--deliver-to", metavar="PLACE", show_default=False,
        help="With no scenario: the taught place this robot brings what it finds to (default: "
             "the run says, with onsite run --deliver-to PLACE or in the request).")] = None,
    map_file: Annotated[Path | None, typer.Option(
        "--map", metavar="YAML", dir_okay=False, show_default=False,
        help="The robot's own map (map_server YAML with its PGM or PNG): each place's goal goes "
             "to the nearest free cell --clearance from walls; places in walls are named.")] = None,
    clearance: Annotated[float, number_option(
        "--clearance", low=0, high=10, metavar="METRES",
        help="How far a place's goal keeps from walls and unmapped space on --map.")] = 0.3,
    setup_timeout: Annotated[float, number_option(
        "--setup-timeout", low=0, above=True, high=MAX_DURATION, metavar="SECONDS",
        help="How long the backend's setup (connecting to the robot) may take.")] = SETUP_TIMEOUT,
) -> None:
    """Serve one robot: liveliness, knowledge and map queries, skill execution, step events."""
    from onsite.cli.names import default_scenario
    from onsite.fleet.robot.robot_backends import SIMULATED
    from onsite.fleet.robot.robot_process import RobotOptions, check_own_knowledge, serve_robot

    bag.check_unused()
    if scenario is None and backend in (None, SIMULATED):
        scenario = default_scenario()
    options = RobotOptions(robot=robot, scenario=scenario, site=site, deliver_to=deliver_to,
                           map=map_file,
                           clearance=clearance,
                           endpoints=endpoints(connect, listen, zenoh_config, links), fleet=fleet.name,
                           knowledge=knowledge, observations=observations, backend=backend,
                           backend_config=ros_config,
                           bag=None if bag.bag is None else (bag.bag, bag.topics()),
                           time_scale=time_scale, seed=seed, setup_timeout=setup_timeout)
    try:
        check_own_knowledge(options)
    except UsageError as err:
        raise UsageError(f"--backend {backend}: give this robot its own knowledge with "
                         "--knowledge FILE, --observations FILE or --bag PATH (learned and "
                         "paper_tables are made from the scenario: simulated robots only)") from err
    asyncio.run(serve_robot(options))
