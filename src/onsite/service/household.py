"""The fleet the service runs on: one given (``--fleet``), or a simulated household it starts
itself, owns and stops; and what the service asks of it (robots, their knowledge, the world).

A fleet the service starts is an ordinary local fleet (``onsite fleet up``'s processes and state
file), so it outlives the service: a service killed and started again finds it up, with the
world as the earlier tasks left it and every robot's record of the calls it ran (exactly once
across the restart), and takes it over instead of starting another.
"""

from __future__ import annotations

import asyncio
import socket
from dataclasses import dataclass
from pathlib import Path

from onsite.fleet.manage.launcher import alive, fleet_up, not_ours, stop_fleet
from onsite.fleet.manage.local import local_endpoints
from onsite.fleet.manage.state_file import read_state
from onsite.fleet.run.coordinator import Fleet
from onsite.fleet.run.journal import Recorded
from onsite.fleet.wire.discovery import (
    RobotRow,
    fleet_knowledge,
    fleet_site,
    fleet_status,
    live_robots,
    query_robots,
)
from onsite.fleet.wire.protocol import WorldState
from onsite.fleet.wire.session import Bridge, Endpoints, check_name, close_session, open_session
from onsite.fleet.world.world_process import world_state
from onsite.knowledge import KnowledgeSet
from onsite.site import Site


@dataclass(frozen=True)
class Household:
    """Fleet ``name`` at ``endpoints``; ``owned`` when this service started it (it stops it);
    ``observations``: each task's robots append what they saw to their logs (opt-in)."""

    name: str
    endpoints: Endpoints
    owned: bool = False
    wait_timeout: float = 10.0
    busy_timeout: float = 30.0
    observations: Path | None = None
    fresh: bool = False
    """Started by this start of the service (its world and robots new): nothing to resume on it."""
    members: tuple[str, ...] = ()
    """The robots the fleet's state file names (listed even when not live); none when unknown."""

    def provider(self, robots: list[str], replay: dict[str, list[Recorded]] | None = None) -> Fleet:
        """The fleet as one task's robot provider: those robots only (resuming: its calls)."""
        return Fleet(endpoints=self.endpoints, name=self.name, wait=list(robots),
                     wait_timeout=self.wait_timeout, replay=replay, busy_timeout=self.busy_timeout)

    def stop(self) -> None:
        """Stop the fleet's processes when this service started them."""
        if self.owned:
            stop_fleet(self.name)


def given_fleet(name: str, connect: list[str] | None, config: Path | None,
                wait_timeout: float = 10.0) -> Household:
    """A fleet started elsewhere: where the options say, else as its state file here says."""
    where, members = local_endpoints(check_name(name, "fleet name"), connect, config)
    return Household(name, where, owned=False, wait_timeout=wait_timeout, members=tuple(members or ()))


def own_fleet(name: str, scenario: str, knowledge: str, time_scale: float, seed: int) -> Household:
    """The simulated household fleet ``name``: taken over when a service before left it up,
    else started (router on a free port of 127.0.0.1, linked through it)."""
    check_name(name, "fleet name")
    state = read_state(name)
    fresh = state is None or not any(alive(p.pid) and not_ours(p, state.token) is None
                                     for p in state.processes)
    if fresh:
        from onsite.knowledge_sets import resolve_knowledge
        from onsite.scenario import load_scenario

        sc = load_scenario(scenario)
        resolve_knowledge(knowledge, sc, seed=seed)  # learned once here, not by each robot
        extra = ["--time-scale", str(time_scale), "--seed", str(seed), "--knowledge", knowledge]
        fleet_up(scenario, list(sc.robots), name, f"tcp/127.0.0.1:{free_port()}",
                 ["--seed", str(seed)], extra, links="hub")
    where, members = local_endpoints(name, linked=False)
    return Household(name, where, owned=True, fresh=fresh, members=tuple(members or ()))


def free_port() -> int:
    """A TCP port of 127.0.0.1 nothing listens on (asked of the system)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


class Lookout:
    """The service's own session on the fleet: who is live, what they know, the world."""

    def __init__(self, household: Household) -> None:
        self.household = household
        self.session = open_session(household.endpoints)
        self.bridge = Bridge(self.session, asyncio.get_running_loop())

    def close(self) -> None:
        self.bridge.close()
        close_session(self.session)

    async def knowledge(self) -> tuple[Site, KnowledgeSet]:
        """The site and knowledge the live robots report (what a task is planned from)."""
        name = self.household.name
        ids = await live_robots(self.bridge, name)
        if not ids:
            return fleet_site({}, name), {}
        reports = await query_robots(self.bridge, name, ids)
        return fleet_site(reports), fleet_knowledge(reports)

    async def robots(self) -> list[RobotRow]:
        return await fleet_status(self.bridge, self.household.name)

    async def world(self) -> WorldState | None:
        return await world_state(self.bridge, self.household.name)
