"""The simulated household as a robot provider: in-process, in simulated time, with faults."""

from __future__ import annotations

from collections.abc import AsyncIterator
from contextlib import asynccontextmanager
from dataclasses import dataclass

from onsite.execution.clock import SimulatedClock
from onsite.execution.stop import Stop
from onsite.knowledge import KnowledgeSet
from onsite.runs.robots import Robots, RobotSession, refuse
from onsite.runs.spec import RunSpec
from onsite.scenario import Scenario
from onsite.sim.household import SimulatedHousehold


@dataclass(frozen=True)
class SimulatedRobots:
    """The scenario's robots in a simulated household seeded with the spec's seed, its faults
    injected; the site they report is the scenario's known side (never its truth)."""

    scenario: Scenario
    knowledge: KnowledgeSet

    @asynccontextmanager
    async def open(self, spec: RunSpec, stop: Stop) -> AsyncIterator[RobotSession]:
        refuse(spec, "simulated robots in this process", faults=False)
        world = SimulatedHousehold(self.scenario, seed=spec.seed, faults=list(spec.faults))
        yield RobotSession(Robots(self.scenario.reported_site(), self.knowledge, world.backends(),
                                  SimulatedClock(), spec.deadline.limit(None),
                                  spec.knowledge_name))
