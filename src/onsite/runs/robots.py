"""Robot providers: what a run executes on. Each opens, for one spec, the site, the robots'
knowledge, one backend per robot, the clock and the call deadlines (``Robots``), and may settle
the result afterwards (a fleet asks its robots and world what became of each object).

``YourRobots`` are backends you give; ``SimulatedRobots`` (``onsite.runs.simulated``) the
simulated household; ``onsite.fleet.Fleet`` the live robot processes of a fleet.
"""

from __future__ import annotations

from collections.abc import AsyncIterator, Mapping
from contextlib import AbstractAsyncContextManager, asynccontextmanager
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Protocol

from onsite.errors import UsageError
from onsite.execution.backend import AnyBackend
from onsite.execution.clock import Clock, SimulatedClock
from onsite.execution.executor import Deadline
from onsite.execution.stop import Stop
from onsite.knowledge import KnowledgeSet
from onsite.site import Site

if TYPE_CHECKING:
    from onsite.runs.result import Plan, RunResult
    from onsite.runs.spec import RunSpec


@dataclass(frozen=True)
class Robots:
    """What a run executes on: the site the planner sees, each robot's knowledge, a backend
    per robot, the clock, each call's deadline, and the robots' time scales where known."""

    site: Site
    knowledge: KnowledgeSet
    backends: Mapping[str, AnyBackend]
    clock: Clock = field(default_factory=SimulatedClock)
    deadline: Deadline = 120.0
    knowledge_name: str = ""
    time_scales: Mapping[str, float] | None = None


class RobotSession:
    """The robots of one run; ``planned`` hears each plan, ``finish`` settles the result."""

    def __init__(self, robots: Robots) -> None:
        self.robots = robots

    def planned(self, plan: Plan) -> None:
        """A plan was made (nothing to do by default)."""

    async def finish(self, result: RunResult) -> RunResult:
        """The result as the robots' world says it ended (as the trace says, by default)."""
        return result


class RobotProvider(Protocol):
    """Opens the robots for one run (``async with provider.open(spec, stop) as session``)."""

    def open(self, spec: RunSpec, stop: Stop) -> AbstractAsyncContextManager[RobotSession]: ...


def refuse(spec: RunSpec, what: str, *, faults: bool = True, journal: bool = True) -> None:
    """Refuse the settings these robots cannot honour, in one line naming them."""
    if faults and spec.faults:
        raise UsageError(f"faults are injected into simulated robots; {what} take none",
                         param="fault")
    if journal and spec.journal is not None:
        raise UsageError(f"a journal records a fleet run's calls; {what} keep none",
                         param="journal")


@dataclass(frozen=True)
class YourRobots:
    """Backends you give, one per robot of ``site``, with their knowledge; ``deadline`` None
    takes the spec's policy (its ``seconds``, else its fallback)."""

    site: Site
    knowledge: KnowledgeSet
    backends: Mapping[str, AnyBackend]
    clock: Clock | None = None
    deadline: Deadline | None = None

    @asynccontextmanager
    async def open(self, spec: RunSpec, stop: Stop) -> AsyncIterator[RobotSession]:
        refuse(spec, "your own robots")
        missing = [r for r in self.site.robots if r not in self.backends]
        if missing:
            raise UsageError(f"no backend for robot(s) {', '.join(missing)}: give one per robot "
                             "of the site", param="backends")
        deadline = self.deadline if self.deadline is not None else spec.deadline.limit(None)
        yield RobotSession(Robots(self.site, self.knowledge, self.backends,
                                  self.clock or SimulatedClock(), deadline, spec.knowledge_name))
