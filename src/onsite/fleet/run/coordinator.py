"""The fleet as a robot provider: discover its live robots, plan from what they report, run
them in real time (``onsite.run(spec, Fleet(...))``).

Every planner works unchanged: the site and knowledge it sees are the robots' answers (the
coordinator never reads a scenario). Each robot is a ``RemoteRobotBackend``; calls run on a
wall clock with a deadline per call from the skill's expected duration as the robot reports it.
The run is journaled (plan, calls, outcomes) so it can be resumed; after a lost call each
object's fate is asked, not guessed (``report.reconcile``).
"""

from __future__ import annotations

import asyncio
import logging
from collections.abc import AsyncIterator, Mapping
from contextlib import asynccontextmanager
from dataclasses import dataclass, field
from pathlib import Path

from onsite.errors import UsageError
from onsite.execution.backend import AnyBackend
from onsite.execution.clock import WallClock
from onsite.execution.stop import Stop
from onsite.fleet.manage.local import local_endpoints
from onsite.fleet.run.journal import Journal, Recorded, RunEnded, RunStarted, new_run_id, runs_dir
from onsite.fleet.run.remote import Liveliness, RemoteRobotBackend
from onsite.fleet.run.replay import ReplayBackend
from onsite.fleet.run.report import reconcile
from onsite.fleet.run.run_control import after_the_run, fresh_world, holdings, left_over
from onsite.fleet.wire.discovery import (
    Wanted,
    busy_note,
    fleet_knowledge,
    fleet_site,
    idle_robots,
    link_directly,
    query_robots,
    wait_for_robots,
)
from onsite.fleet.wire.protocol import RobotInfo
from onsite.fleet.wire.session import (
    DEFAULT_ENDPOINT,
    DEFAULT_FLEET,
    Bridge,
    Endpoints,
    check_name,
    close_session,
    open_session,
)
from onsite.planning import PlannerProtocol
from onsite.planning.allocate.cost import in_run_clock
from onsite.runs import (
    DeadlinePolicy,
    Plan,
    Robots,
    RobotSession,
    RunHooks,
    RunResult,
    RunSpec,
    run,
    run_spec,
)

log = logging.getLogger(__name__)
REPORTED = "reported by the robots"


@dataclass(frozen=True)
class Fleet:
    """The live robots of fleet ``name`` at ``endpoints``: wait for ``wait`` (a count, ids, or
    whoever is live) up to ``wait_timeout`` s, and for a robot busy with another run's call up
    to ``busy_timeout`` s (None: ``wait_timeout``); ``fresh`` resets its simulated world first;
    ``members`` (the robots ``fleet up`` started) leaves any other live robot out, as an alarm;
    ``replay`` (a journaled run's calls, resuming) answers those calls from the journal."""

    endpoints: Endpoints = field(default_factory=lambda: Endpoints(connect=(DEFAULT_ENDPOINT,)))
    name: str = DEFAULT_FLEET
    wait: Wanted = None
    wait_timeout: float = 10.0
    fresh: bool = False
    members: list[str] | None = None
    replay: Mapping[str, list[Recorded]] | None = None
    busy_timeout: float | None = None

    @classmethod
    def local(cls, name: str = DEFAULT_FLEET, *, connect: list[str] | None = None,
              zenoh_config: Path | None = None, wait: Wanted = None, wait_timeout: float = 10.0,
              fresh: bool = False, replay: Mapping[str, list[Recorded]] | None = None) -> Fleet:
        """The fleet ``onsite fleet up`` started on this machine, found from its state file
        (endpoints, keys, links, the robots it started), unless ``connect`` or ``zenoh_config``
        say where it is; robots named in ``wait`` are used even if it did not start them."""
        where, members = local_endpoints(check_name(name, "fleet name"), connect, zenoh_config)
        return cls(where, name, wait, wait_timeout, fresh,
                   None if isinstance(wait, list) else members, replay)

    @asynccontextmanager
    async def open(self, spec: RunSpec, stop: Stop) -> AsyncIterator[RobotSession]:
        if spec.faults:
            raise UsageError("faults are injected into a fleet's simulated world when the fleet "
                             "starts; a run on a fleet takes none", param="fault")
        check_name(self.name, "fleet name")
        journal = Journal(spec.journal or runs_dir() / f"{new_run_id()}.jsonl",
                          on_failure=lambda _: stop.set("its journal could not be written"))
        session = open_session(self.endpoints)
        bridge = Bridge(session, asyncio.get_running_loop(), direct=self.endpoints.peer)
        try:
            journal.write(RunStarted(instruction=spec.instruction, planner=spec.planner.name,
                                     fleet=self.name, seed=spec.seed,
                                     resumed=self.replay is not None))
            yield await self._session(spec, stop, bridge, journal)
        except Exception as err:
            if journal.failure is None or err is journal.failure:
                raise
            raise journal.failure from err  # what went wrong first, not what it led to
        finally:
            journal.close()
            bridge.close()
            close_session(session)
        if journal.failure is not None:  # a run that went on without its journal ends with it
            raise journal.failure

    async def _session(self, spec: RunSpec, stop: Stop, bridge: Bridge,
                       journal: Journal) -> FleetSession:
        liveliness = Liveliness(bridge, self.name)
        ids = only_members(await wait_for_robots(bridge, self.name, self.wait, self.wait_timeout),
                           self)
        ids, notes = await self._idle(bridge, ids)
        if self.fresh:
            await fresh_world(bridge, self.name)
        else:
            notes += await left_over(bridge, self.name)
        reports = await query_robots(bridge, self.name, ids)
        await link_directly(bridge, self.name)
        before = [*notes, *await holdings(bridge, self.name, ids)]
        infos = {r: info for r, (info, _) in reports.items()}
        remotes = {r: RemoteRobotBackend(bridge, self.name, r, liveliness, call_log=journal.call,
                                         stop=stop) for r in ids}
        log.info("fleet %s: robots %s; journal %s", self.name, ", ".join(ids), journal.path)
        expected = {r: {s.value: v for s, v in info.expected.items()} for r, info in infos.items()}
        robots = Robots(fleet_site(reports), fleet_knowledge(reports), self._backends(remotes),
                        WallClock(), spec.deadline.for_robots(expected),
                        spec.knowledge_name or REPORTED,
                        {r: info.time_scale for r, info in infos.items()})
        return FleetSession(robots, bridge, self.name, journal, liveliness, infos, before)

    async def _idle(self, bridge: Bridge, ids: list[str]) -> tuple[list[str], list[str]]:
        """The robots free for this run (each busy one waited for up to ``busy_timeout`` s) and
        a note for each left out; none free is a usage error naming their calls."""
        joined = frozenset(c.id for calls in (self.replay or {}).values() for c in calls)
        patience = self.wait_timeout if self.busy_timeout is None else self.busy_timeout
        busy = await idle_robots(bridge, self.name, ids, patience, joined)
        notes = [busy_note(s) for s in busy.values()]
        for note in notes:
            log.warning("%s", note)
        free = [r for r in ids if r not in busy]
        if not free:
            raise UsageError(f"every robot of fleet {self.name} is still running another run's "
                             f"call ({'; '.join(notes)}): wait for them, or give a longer "
                             "wait timeout", param="wait_timeout")
        return free, notes

    def _backends(self, remotes: dict[str, RemoteRobotBackend]) -> Mapping[str, AnyBackend]:
        """The remote robots; resuming, each answers its journaled calls from the journal first."""
        if self.replay is None:
            return remotes
        return {r: ReplayBackend(b, list(self.replay.get(r, []))) for r, b in remotes.items()}


class FleetSession(RobotSession):
    """One run's robots on the fleet: its plans journaled, its result reconciled with what the
    robots and the world say, its costs in wall seconds."""

    def __init__(self, robots: Robots, bridge: Bridge, fleet: str, journal: Journal,
                 liveliness: Liveliness, infos: dict[str, RobotInfo], before: list[str]) -> None:
        super().__init__(robots)
        self.bridge, self.fleet, self.journal = bridge, fleet, journal
        self.liveliness, self.infos, self.before = liveliness, infos, before

    def planned(self, plan: Plan) -> None:
        self.journal.plan(plan)

    async def finish(self, result: RunResult) -> RunResult:
        facts = await after_the_run(self.bridge, self.fleet, result, self.liveliness)
        result = in_wall_seconds(reconcile(result, facts), self.infos)
        self.journal.write(RunEnded(success=result.success))
        notes = [*self.before, f"journal: {self.journal.path}"]
        return result.model_copy(update={"notes": [*result.notes, *notes]})


def only_members(live: list[str], fleet: Fleet) -> list[str]:
    """The live robots that belong to the fleet (all, when its members are not known); any other
    is an impostor or a robot started by hand: left out, in one line."""
    members, name = fleet.members, fleet.name
    if members is None:
        return live
    others = [r for r in live if r not in members]
    if others:
        log.warning("ALARM: robot(s) %s live on fleet %s are not among the robots fleet up started "
                    "(%s): left out of this run (name them as the robots to wait for to use them)",
                    ", ".join(others), name, ", ".join(members))
    ids = [r for r in live if r in members]
    if not ids:
        raise UsageError(f"none of fleet {name}'s robots ({', '.join(members)}) is live: start "
                         "them (onsite fleet up) or name others to wait for", param="wait")
    return ids


def in_wall_seconds(result: RunResult, infos: Mapping[str, RobotInfo]) -> RunResult:
    """The run's expected costs in wall seconds: each robot's simulated ones times its time scale."""
    scale = {r: info.time_scale for r, info in infos.items()}
    return result.model_copy(update={"allocation": in_run_clock(result.allocation, scale),
                                     "initial_allocation": in_run_clock(result.initial_allocation,
                                                                        scale)})



def run_fleet(instruction: str, planner: PlannerProtocol, fleet: Fleet, *, seed: int = 0,
              adapt: bool | None = None, hooks: RunHooks | None = None,
              journal: Path | None = None,
              deadline: DeadlinePolicy | None = None) -> RunResult:
    """One instruction on the fleet's live robots, from synchronous code."""
    return asyncio.run(arun_fleet(instruction, planner, fleet, seed=seed, adapt=adapt, hooks=hooks,
                                  journal=journal, deadline=deadline))


async def arun_fleet(instruction: str, planner: PlannerProtocol, fleet: Fleet, *, seed: int = 0,
                     adapt: bool | None = None, hooks: RunHooks | None = None,
                     journal: Path | None = None,
                     deadline: DeadlinePolicy | None = None) -> RunResult:
    """The same as ``run_fleet``, awaitable."""
    spec = run_spec(instruction=instruction, planner=planner, adapt=adapt, seed=seed,
                    journal=journal, deadline=deadline or DeadlinePolicy())
    return await run(spec, fleet, hooks)
