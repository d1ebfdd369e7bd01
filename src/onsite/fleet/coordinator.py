"""The coordinator: discover the fleet, plan from what the robots report, run them in real time.

Every planner works unchanged: the site and knowledge it sees are the robots' answers. Each
robot is a ``RemoteRobotBackend``; the executor runs them concurrently on a wall clock with a
deadline per call from the skill's expected duration as the robot reports it.
"""

from __future__ import annotations

import asyncio
import logging
from collections.abc import Callable
from dataclasses import dataclass, field

from onsite.core.skills import SkillCall
from onsite.execution.clock import WallClock
from onsite.execution.executor import Observer
from onsite.fleet.discovery import Wanted, fleet_knowledge, fleet_site, query_robots, wait_for_robots
from onsite.fleet.protocol import RobotInfo
from onsite.fleet.remote import Liveliness, RemoteRobotBackend
from onsite.fleet.report import mark_lost_in_transit
from onsite.fleet.session import (
    DEFAULT_ENDPOINT,
    DEFAULT_FLEET,
    Bridge,
    Endpoints,
    check_name,
    close_session,
    open_session,
)
from onsite.knowledge import KnowledgeSet
from onsite.pipeline import RunResult, arun_instruction
from onsite.planning.planners.base import PlannerProtocol as Planner
from onsite.site import Site

Watch = Callable[[Site, KnowledgeSet], Observer | None]
"""Called once the robots have answered, with the site and knowledge they reported; the
observer it returns (if any) is told of each step and reallocation of the run."""

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class FleetOptions:
    """Where the fleet is and how long to wait: for robots, and per call (factor x expected + margin)."""

    endpoints: Endpoints = field(default_factory=lambda: Endpoints(connect=(DEFAULT_ENDPOINT,)))
    fleet: str = DEFAULT_FLEET
    wait: Wanted = None
    wait_timeout: float = 10.0
    deadline_factor: float = 2.0
    deadline_margin: float = 2.0


def call_deadlines(infos: dict[str, RobotInfo], factor: float,
                   margin: float) -> Callable[[str, SkillCall], float]:
    """Each call's deadline in wall seconds: ``factor`` x its expected duration + ``margin``."""
    def deadline(robot: str, call: SkillCall) -> float:
        return factor * infos[robot].expected.get(call.skill, 60.0) + margin

    return deadline


async def arun_fleet(instruction: str, planner: Planner, options: FleetOptions,
                     knowledge_name: str = "reported by the robots", seed: int = 0,
                     watch: Watch | None = None) -> RunResult:
    """Plan ``instruction`` for the live robots of the fleet and execute it on them."""
    check_name(options.fleet, "fleet name")
    session = open_session(options.endpoints)
    bridge = Bridge(session, asyncio.get_running_loop())
    try:
        liveliness = Liveliness(bridge, options.fleet)
        ids = await wait_for_robots(bridge, options.fleet, options.wait, options.wait_timeout)
        reports = await query_robots(bridge, options.fleet, ids)
        infos = {r: info for r, (info, _) in reports.items()}
        backends = {r: RemoteRobotBackend(bridge, options.fleet, r, liveliness) for r in ids}
        log.info("fleet %s: robots %s", options.fleet, ", ".join(ids))
        site, knowledge = fleet_site(reports), fleet_knowledge(reports)
        result = await arun_instruction(
            instruction, site, knowledge, planner, backends,
            clock=WallClock(), deadline=call_deadlines(infos, options.deadline_factor,
                                                       options.deadline_margin),
            knowledge_name=knowledge_name, seed=seed,
            observer=watch(site, knowledge) if watch is not None else None)
        return mark_lost_in_transit(result)
    finally:
        bridge.close()
        close_session(session)


def run_fleet(instruction: str, planner: Planner, options: FleetOptions,
              knowledge_name: str = "reported by the robots", seed: int = 0,
              watch: Watch | None = None) -> RunResult:
    """The same as ``arun_fleet``, from synchronous code (the CLI)."""
    return asyncio.run(arun_fleet(instruction, planner, options, knowledge_name, seed, watch))
