"""The coordinator: discover the fleet, plan from what the robots report, run them in real time.

Every planner works unchanged: the site and knowledge it sees are the robots' answers (the
coordinator never reads a scenario). Each robot is a ``RemoteRobotBackend``; the executor runs
them concurrently on a wall clock with a deadline per call from the skill's expected duration
as the robot reports it. The run is journaled (plan, calls, outcomes) so it can be resumed;
after a lost call each object's fate is asked, not guessed (``report.reconcile``).
"""

from __future__ import annotations

import asyncio
import logging
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

from onsite.core.skills import SkillCall
from onsite.errors import UsageError
from onsite.execution.backend import AnyBackend
from onsite.execution.clock import WallClock
from onsite.execution.executor import Observer, RunObserver, safely
from onsite.fleet.discovery import Wanted, fleet_knowledge, fleet_site, query_robots, wait_for_robots
from onsite.fleet.journal import Journal, RunRecord, journal_path, new_run_id, read_journal, runs_dir
from onsite.fleet.protocol import RobotInfo
from onsite.fleet.remote import Liveliness, RemoteRobotBackend, Stop
from onsite.fleet.replay import ReplayBackend, ReplayPlanner, StopAware
from onsite.fleet.report import reconcile
from onsite.fleet.run_control import Interrupts, after_the_run, fresh_world, holdings, interrupted_note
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
from onsite.pipeline import Plan, PlanHook, RunResult, arun_instruction
from onsite.planning.allocate.cost import in_run_clock
from onsite.planning.planners.base import PlannerProtocol as Planner
from onsite.site import Site

Watch = Callable[[Site, KnowledgeSet], Observer | None]
"""Called once the robots have answered, with the site and knowledge they reported; the
observer it returns (if any) is told of each step and reallocation of the run."""

log = logging.getLogger(__name__)


@dataclass(frozen=True)
class FleetOptions:
    """Where the fleet is and how long to wait: for robots, and per call (factor x expected +
    margin); ``fresh`` resets the simulated world first; ``journal`` (a JSONL file, default the
    cache's runs folder) records the run; ``resume`` continues a journaled run; ``signals``
    makes SIGINT/SIGTERM end the run cleanly with its partial result; ``members`` (the robots
    ``fleet up`` started, from its state file) leaves any other live robot out, as an alarm."""

    endpoints: Endpoints = field(default_factory=lambda: Endpoints(connect=(DEFAULT_ENDPOINT,)))
    fleet: str = DEFAULT_FLEET
    wait: Wanted = None
    wait_timeout: float = 10.0
    deadline_factor: float = 2.0
    deadline_margin: float = 2.0
    fresh: bool = False
    journal: str | None = None
    resume: str | None = None
    signals: bool = False
    members: list[str] | None = None


def only_members(live: list[str], options: FleetOptions) -> list[str]:
    """The live robots that belong to the fleet (all, when its members are not known); any other
    is an impostor or a robot started by hand: left out, in one line."""
    if options.members is None:
        return live
    others = [r for r in live if r not in options.members]
    if others:
        log.warning("ALARM: robot(s) %s live on fleet %s are not among the robots fleet up started "
                    "(%s): left out of this run (name them with --wait-robots to use them)",
                    ", ".join(others), options.fleet, ", ".join(options.members))
    ids = [r for r in live if r in options.members]
    if not ids:
        raise UsageError(f"none of fleet {options.fleet}'s robots ({', '.join(options.members)}) "
                         "is live: start them (onsite fleet up) or name others with --wait-robots")
    return ids


def call_deadlines(infos: dict[str, RobotInfo], factor: float,
                   margin: float) -> Callable[[str, SkillCall], float]:
    """Each call's deadline in wall seconds: ``factor`` x its expected duration + ``margin``."""
    def deadline(robot: str, call: SkillCall) -> float:
        return factor * infos[robot].expected.get(call.skill, 60.0) + margin

    return deadline


def _hooks(*hooks: PlanHook | None) -> PlanHook:
    def tell(plan: Plan) -> None:
        for hook in hooks:
            if hook is not None:
                hook(plan)

    return tell


async def arun_fleet(instruction: str, planner: Planner, options: FleetOptions,
                     knowledge_name: str = "reported by the robots", seed: int = 0,
                     watch: Watch | None = None, on_plan: PlanHook | None = None) -> RunResult:
    """Plan ``instruction`` for the live robots of the fleet and execute it on them (with
    ``options.resume``, continue that journaled run: ``instruction`` may then be empty)."""
    check_name(options.fleet, "fleet name")
    record = read_journal(journal_path(options.resume)) if options.resume else None
    if record is not None:
        instruction, planner = instruction or record.instruction, ReplayPlanner(planner, record)
    run = options.journal or (options.resume if record is not None else None)
    journal = Journal(journal_path(run) if run else runs_dir() / f"{new_run_id()}.jsonl")
    session = open_session(options.endpoints)
    bridge = Bridge(session, asyncio.get_running_loop())
    stop = Stop()
    interrupts = Interrupts(stop) if options.signals else None
    try:
        journal.write("run", instruction=instruction, planner=planner.name, fleet=options.fleet,
                      seed=seed, resumed=record is not None)
        liveliness = Liveliness(bridge, options.fleet)
        ids = only_members(await wait_for_robots(bridge, options.fleet, options.wait,
                                                 options.wait_timeout), options)
        if options.fresh:
            await fresh_world(bridge, options.fleet)
        reports = await query_robots(bridge, options.fleet, ids)
        before = await holdings(bridge, options.fleet, ids)
        infos = {r: info for r, (info, _) in reports.items()}
        remotes = {r: RemoteRobotBackend(bridge, options.fleet, r, liveliness, call_log=journal.call,
                                         stop=stop) for r in ids}
        log.info("fleet %s: robots %s; journal %s", options.fleet, ", ".join(ids), journal.path)
        site, knowledge = fleet_site(reports), fleet_knowledge(reports)
        observer = watch(site, knowledge) if watch is not None else None
        if isinstance(observer, RunObserver):
            scales = {r: info.time_scale for r, info in infos.items()}
            safely(lambda: observer.time_scales(scales), "the robots' time scales")
        result = await arun_instruction(
            instruction, site, knowledge, StopAware(planner, stop.is_set), _backends(remotes, record),
            clock=WallClock(), deadline=call_deadlines(infos, options.deadline_factor,
                                                       options.deadline_margin),
            knowledge_name=knowledge_name, seed=seed,
            observer=observer,
            on_plan=_hooks(journal.plan, on_plan))
        result = reconcile(result, await after_the_run(bridge, options.fleet, result, liveliness))
        result = in_wall_seconds(result, infos)
        notes = [*before, *([interrupted_note(interrupts.signal)] if interrupts and stop.is_set()
                            else []), f"journal: {journal.path}"]
        journal.write("end", success=result.success, interrupted=stop.is_set())
        return result.model_copy(update={"notes": [*result.notes, *notes]})
    finally:
        if interrupts is not None:
            interrupts.close()
        journal.close()
        bridge.close()
        close_session(session)


def in_wall_seconds(result: RunResult, infos: Mapping[str, RobotInfo]) -> RunResult:
    """The run's expected costs in wall seconds: each robot's simulated ones times its time scale."""
    scale = {r: info.time_scale for r, info in infos.items()}
    return result.model_copy(update={"allocation": in_run_clock(result.allocation, scale),
                                     "initial_allocation": in_run_clock(result.initial_allocation,
                                                                        scale)})


def _backends(remotes: dict[str, RemoteRobotBackend],
              record: RunRecord | None) -> Mapping[str, AnyBackend]:
    """The remote robots; resuming, each answers its journaled calls from the journal first."""
    if record is None:
        return remotes
    return {r: ReplayBackend(b, record.calls.get(r, [])) for r, b in remotes.items()}


def run_fleet(instruction: str, planner: Planner, options: FleetOptions,
              knowledge_name: str = "reported by the robots", seed: int = 0,
              watch: Watch | None = None, on_plan: PlanHook | None = None) -> RunResult:
    """The same as ``arun_fleet``, from synchronous code (the CLI)."""
    return asyncio.run(arun_fleet(instruction, planner, options, knowledge_name, seed, watch,
                                  on_plan))
