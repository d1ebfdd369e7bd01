"""``onsite robot serve``: build one robot (knowledge, backend, what it reports) and serve it."""

from __future__ import annotations

import asyncio
import logging
import os
from collections.abc import Awaitable, Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, TypeVar

from onsite.core.skills import Pose, Skill
from onsite.errors import UsageError
from onsite.execution.backend import AnyBackend, RobotBackend, as_async
from onsite.execution.stop import stop_on_signals
from onsite.fleet.robot.own_site import SitePart, own_part, scenario_part
from onsite.fleet.robot.robot_backends import SETUP_TIMEOUT, SIMULATED, backend_expected, make_robot_backend
from onsite.fleet.robot.robot_server import RobotServer
from onsite.fleet.robot.world_backend import WorldBackend
from onsite.fleet.wire.protocol import RobotInfo, new_incarnation
from onsite.fleet.wire.session import Bridge, Endpoints, check_name, close_session, open_session_waiting
from onsite.fleet.world.world_process import expected_durations
from onsite.knowledge import RobotKnowledge
from onsite.limits import MAX_DURATION, MAX_TIME_SCALE
from onsite.scenario import Scenario, load_scenario
from onsite.site import Site

if TYPE_CHECKING:
    from onsite.spatial_concepts.bags import BagTopics

log = logging.getLogger(__name__)
T = TypeVar("T")
DEFAULT_EXPECTED = 60.0
"""Expected wall seconds of a skill on a user's backend that does not say (``expected``)."""
SIMULATED_KNOWLEDGE = ("learned", "paper_tables")
"""Knowledge sets made from the scenario (its simulated visits, the paper's tables): for the
simulated robot only; a real robot brings its own."""
SLOW_SETUP = 5.0
"""Seconds after which a setup still running is said in the log."""


@dataclass(frozen=True)
class RobotOptions:
    """Everything ``onsite robot serve`` takes."""

    robot: str
    scenario: str | None
    endpoints: Endpoints
    fleet: str = "default"
    knowledge: str | None = None
    observations: Path | None = None
    bag: tuple[Path, BagTopics] | None = None
    backend: str | None = None
    backend_config: Path | None = None
    time_scale: float = 1.0
    seed: int = 0
    setup_timeout: float = SETUP_TIMEOUT
    deliver_to: str | None = None
    map: Path | None = None
    clearance: float = 0.3
    site: Path | None = None


def robot_knowledge(sc: Scenario | None, robot: str, options: RobotOptions,
                    site: Site | None = None) -> RobotKnowledge:
    """The robot's own knowledge, and only its own: learned from its observation log or bag
    (its places named by its zone's rooms when it is part of a given site), read from a file or
    set (which may hold this robot's knowledge alone), or learned from its own visits."""
    if options.observations is not None or options.bag is not None:
        from onsite.spatial_concepts import learn_robot, read_observations
        from onsite.spatial_concepts.bags import read_bag

        if options.knowledge is not None or None not in (options.observations, options.bag):
            raise UsageError("a robot learns from its observations or its bag, or reads its "
                             "knowledge: one of them", param="observations")
        words = None if site is None else site.zone_of(robot).rooms
        if options.bag is not None:
            return learn_robot(robot, read_bag(*options.bag), seed=options.seed, place_words=words)
        assert options.observations is not None
        return learn_robot(robot, read_observations(options.observations), seed=options.seed,
                           place_words=words)
    from onsite.fleet.robot.own_knowledge import own_knowledge

    return own_knowledge(options.knowledge or "learned", sc, robot, seed=options.seed)


def on_its_map(knowledge: RobotKnowledge, options: RobotOptions) -> RobotKnowledge:
    """The knowledge with each place's goal on free space of the robot's map (if it has one),
    each goal moved and each region in a wall said once at start."""
    if options.map is None:
        return knowledge
    from onsite.occupancy import load_map
    from onsite.spatial_concepts.on_map import on_free_space, place_notes

    grid = load_map(options.map)
    for line in place_notes(knowledge, grid):
        log.warning("%s", line)
    moved, notes = on_free_space(knowledge, grid, options.clearance)
    for line in notes:
        log.warning("%s", line)
    return moved


def _knowledge_source(options: RobotOptions) -> str:
    """Where the robot's knowledge came from, as a user named it."""
    if options.bag is not None:
        return f"bag {options.bag[0]}"
    if options.observations is not None:
        return f"observations {options.observations}"
    return f"knowledge {options.knowledge or 'learned'!r}"


def user_backend(spec: str, robot: str, config: Path | None = None) -> AnyBackend:
    """The backend ``spec`` names (``ros1`` or ``module:Class``, made as ``Class(robot)``, or
    ``Class(robot, config)`` given its config file)."""
    return make_robot_backend(spec, robot, config)


def robot_info(part: SitePart, knowledge: RobotKnowledge, options: RobotOptions,
               expected: dict[Skill, float], incarnation: str = "") -> RobotInfo:
    """What the robot reports about itself: its part of the site, its places, its skills'
    durations and what it can hold."""
    return RobotInfo(robot=part.spec.id, site=part.site, spec=part.spec, zone=part.zone,
                     rooms=part.rooms, places=knowledge.place_names(), labels=part.labels,
                     expected=expected, backend=options.backend or SIMULATED,
                     time_scale=options.time_scale, pid=os.getpid(), incarnation=incarnation)


def posed_by_config(knowledge: RobotKnowledge, poses: Mapping[str, Pose]) -> RobotKnowledge:
    """The knowledge with a pose for every place it knows by name alone that the robot's own
    config poses (its ``places:``); a learned position is kept."""
    places = [p if p.pose is not None or p.name not in poses
              else p.model_copy(update={"pose": poses[p.name], "poses": [poses[p.name]]})
              for p in knowledge.places]
    return knowledge.model_copy(update={"places": places})


def site_part(site: Site | None, knowledge: RobotKnowledge, options: RobotOptions,
              capacity: int | None) -> SitePart:
    """The robot's part of the site: its scenario's or site file's, else made from its own
    knowledge."""
    if site is None:
        return own_part(options.robot, knowledge, capacity=capacity, deliver_to=options.deliver_to)
    if options.deliver_to is not None:
        raise UsageError("a delivery place of the robot's own is for a robot with no scenario or "
                         "site file (they name each zone's)", param="deliver_to")
    return scenario_part(site, options.robot, capacity)


def given_site(sc: Scenario | None, options: RobotOptions) -> Site | None:
    """The site the robot is part of: its scenario's, its site file, or none (its knowledge's)."""
    if options.site is None:
        return None if sc is None else sc.site
    from onsite.site_file import load_site

    site = load_site(options.site)
    if options.robot not in site.robots:
        raise UsageError(f"unknown robot {options.robot!r} in site file {options.site}: use one of "
                         f"{', '.join(site.robots)}", param="robot")
    return site


def check_places(knowledge: RobotKnowledge, site: Site | None, source: str) -> None:
    """Every place of the robot's knowledge, however it was made (a file, a log, a bag), must be
    a room of its zone in the given site (else it would navigate nowhere)."""
    if site is None:
        return
    zone = site.zone_of(knowledge.robot)
    for n, name in enumerate(knowledge.place_names()):
        if name not in zone.rooms:
            raise UsageError(f"{source}: robot {knowledge.robot}: places.{n}.name {name!r} is not "
                             f"a room of its zone {zone.id}; use one of {', '.join(zone.rooms)}, "
                             "or serve it with no scenario or site (its places are then its own)",
                             param="knowledge")


def check_options(options: RobotOptions) -> Scenario | None:
    """The options checked, and the robot's scenario (none for a robot defined by its own
    knowledge)."""
    check_name(options.robot, "robot id", param="robot")
    check_name(options.fleet, "fleet name", param="fleet")
    if not 0 < options.time_scale <= MAX_TIME_SCALE:  # NaN fails too
        raise UsageError(f"the time scale must be a number > 0 and <= {MAX_TIME_SCALE:g} (1 = real "
                         "time, 0.01 = 100x faster)", param="time_scale")
    if not 0 < options.setup_timeout <= MAX_DURATION:
        raise UsageError(f"the setup timeout must be a number of seconds > 0 and <= {MAX_DURATION:g}",
                         param="setup_timeout")
    check_own_knowledge(options)
    if options.site is not None and options.scenario is not None:
        raise UsageError("a robot is part of a scenario or of a site file: give one of them",
                         param="site")
    if options.scenario is None:
        if options.backend in (None, SIMULATED):
            raise UsageError("the simulated robot acts in a scenario's world: give its scenario",
                             param="scenario")
        return None
    sc = load_scenario(options.scenario)
    if options.robot not in sc.robots:
        raise UsageError(f"unknown robot {options.robot!r} in scenario {sc.name}: use one of "
                         f"{', '.join(sc.robots)}", param="robot")
    return sc


def check_simulated(options: RobotOptions) -> Scenario:
    """The options of a simulated robot checked, and its scenario."""
    sc = check_options(options)
    assert sc is not None  # a simulated robot without a scenario is refused
    return sc


def check_own_knowledge(options: RobotOptions) -> None:
    """A robot on any backend but the simulated one brings its own knowledge: a file, its
    observations or its bag; learning from the scenario (its truth) is a simulation choice."""
    if options.backend in (None, SIMULATED) or options.observations or options.bag:
        return
    spec = options.knowledge
    if spec is None or spec.partition(":")[0] in SIMULATED_KNOWLEDGE:
        given = "no knowledge" if spec is None else f"knowledge {spec!r}"
        raise UsageError(f"backend {options.backend} with {given}: a real robot needs its own "
                         "knowledge (a knowledge file, its observations or its bag), not one "
                         "made from the scenario", param="knowledge")


async def serve_robot(options: RobotOptions, stop: asyncio.Event | None = None) -> None:
    """Run one robot until ``stop`` is set (or SIGTERM/SIGINT)."""
    sc = check_options(options)
    site = given_site(sc, options)
    knowledge = robot_knowledge(sc, options.robot, options, site)
    if options.backend_config is not None and options.backend in (None, SIMULATED):
        raise UsageError("a ROS config file is for a ROS robot backend (ros1 or ros2)", param="ros_config")
    raw = (None if options.backend in (None, SIMULATED)
           else user_backend(options.backend, options.robot, options.backend_config))
    expected = {} if raw is None else backend_expected(raw, str(options.backend), DEFAULT_EXPECTED)
    own = None if raw is None else as_async(raw)
    if own is not None and own.places and site is None:
        knowledge = posed_by_config(knowledge, own.places)
    knowledge = on_its_map(knowledge, options)
    check_places(knowledge, site, _knowledge_source(options))
    part = site_part(site, knowledge, options, None if own is None else own.capacity)
    stop = stop or stop_on_signals()  # from the start: a signal while it starts ends it cleanly
    session = await until_stopped(stop, open_session_waiting(options.endpoints))
    if session is None:
        log.warning("robot %s: stopped before it reached its hub", options.robot)
        return
    bridge = Bridge(session, asyncio.get_running_loop(), direct=options.endpoints.peer)
    backend: RobotBackend
    incarnation = new_incarnation()
    if own is not None:
        backend = own
    else:
        assert sc is not None  # check_options: the simulated robot has its scenario
        backend = WorldBackend(bridge, options.fleet, options.robot, options.time_scale,
                               incarnation=incarnation)
        expected = {s: v * options.time_scale for s, v in expected_durations(sc, options.robot).items()}
    info = robot_info(part, knowledge, options, expected, incarnation)
    server = RobotServer(bridge, options.fleet, info, knowledge, backend)
    try:
        if await start_within(server, stop, options.setup_timeout):
            await _first(stop, server.fenced)
    finally:
        await server.stop()
        close_session(session)


async def until_stopped(stop: asyncio.Event, work: Awaitable[T]) -> T | None:
    """``work``'s result, or None when ``stop`` is set first (``work`` is then cancelled)."""
    task = asyncio.ensure_future(work)
    stopped = asyncio.ensure_future(stop.wait())
    try:
        await asyncio.wait({task, stopped}, return_when=asyncio.FIRST_COMPLETED)
    finally:
        stopped.cancel()
    if task.done():
        return task.result()
    task.cancel()
    return None


async def start_within(server: RobotServer, stop: asyncio.Event, seconds: float) -> bool:
    """Start the server (its backend's setup included) within ``seconds``: True once live,
    False when ``stop`` came first (a signal); a setup past its deadline is one UsageError line,
    and one that is slow is said while it is waited for."""
    start = asyncio.ensure_future(server.start())
    stopped = asyncio.ensure_future(stop.wait())
    try:
        waited = 0.0
        for wait in (min(SLOW_SETUP, seconds), seconds - min(SLOW_SETUP, seconds)):
            await asyncio.wait({start, stopped}, timeout=wait, return_when=asyncio.FIRST_COMPLETED)
            waited += wait
            if start.done() or stop.is_set():
                break
            log.warning("robot %s: its backend's setup has not finished after %g s (the deadline "
                        "is %g s)", server.info.robot, waited, seconds)
    finally:
        stopped.cancel()
    if start.done():
        start.result()  # its failure, raised
        return True
    start.cancel()
    if stop.is_set():
        log.warning("robot %s: stopped before its backend's setup finished", server.info.robot)
        return False
    raise UsageError(f"robot {server.info.robot}: its backend's setup did not finish within "
                     f"{seconds:g} s; check that the robot is reachable, or allow it longer",
                     param="setup_timeout")


async def _first(*events: asyncio.Event) -> None:
    """Wait until any of ``events`` is set."""
    waits = [asyncio.ensure_future(e.wait()) for e in events]
    try:
        await asyncio.wait(waits, return_when=asyncio.FIRST_COMPLETED)
    finally:
        for w in waits:
            w.cancel()
