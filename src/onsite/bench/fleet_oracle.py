"""The fleet benchmark's references, which read ground truth (ONLY THE BENCHMARK MAY).

``OptimalOracle`` knows every object's true room and allocates as the ``optimal`` planner does
(CP-SAT, then candidates priced by imagined runs: one, the true world, when no skill fails), so
its makespan is the bound the others are measured against.
``noisy_knowledge`` stands in for learned knowledge on generated sites (learning hundreds of
rooms would dominate the benchmark's time): each robot has seen most objects of its zone,
usually at their true room.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

import numpy as np

from onsite.bench.oracle import truth_knowledge
from onsite.context import PlanningContext, RobotView
from onsite.core.skills import Skill
from onsite.knowledge import KnowledgeSet, ObjectPresence, Place, RobotKnowledge
from onsite.planning.allocate.cost import CostModel
from onsite.planning.allocate.optimal import Settings
from onsite.planning.planners.optimal import OptimalPlanner
from onsite.planning.sequence.belief_sequencer import BeliefSequencer, search_tries
from onsite.planning.sequence.grounded import GroundedSequencer, Sequencer
from onsite.planning.types import Allocation, Subtask
from onsite.scenario import Scenario

CERTAIN = CostModel(miss_rate=0.01, seen_prior=1.0, tries=search_tries())


@dataclass
class OptimalOracle(OptimalPlanner):
    """Allocates optimally from the true rooms and goes straight there."""

    scenario: Scenario | None = None
    name: str = "oracle"
    adaptive: bool = False
    settings: Settings = field(default_factory=lambda: Settings(model=CERTAIN, time_limit=2.0))
    _truth: KnowledgeSet = field(default_factory=dict)

    def __post_init__(self) -> None:
        if self.scenario is not None:
            self._truth = truth_knowledge(self.scenario)
            miss = max(self.scenario.simulator.failure_rate(Skill.OBJECT_DETECTION), 0.01)
            self.settings = replace(self.settings, model=replace(CERTAIN, miss_rate=miss))
            if not any(self.scenario.simulator.failure.values()):  # one true world, no luck
                self.imagination = replace(self.imagination, worlds=1)

    def allocate(self, subtasks: list[Subtask], ctx: PlanningContext) -> Allocation:
        return super().allocate(subtasks, self._true(ctx))

    def sequencer(self, view: RobotView, ctx: PlanningContext) -> Sequencer:
        if not view.can_retrieve:
            return GroundedSequencer(view)
        return BeliefSequencer(replace(view, knowledge=self._truth[view.id]),
                              model=self.settings.model)

    def _true(self, ctx: PlanningContext) -> PlanningContext:
        views = {r: replace(v, knowledge=self._truth[r]) for r, v in ctx.robots.items()}
        return PlanningContext(views, ctx.labels, ctx.excluded)


def noisy_knowledge(scenario: Scenario, seed: int = 0, seen: float = 0.8,
                    right: float = 0.85) -> KnowledgeSet:
    """Per robot: each object of its zone seen with probability ``seen``, its most likely place
    the true room with probability ``right`` (else another room of the zone)."""
    rng = np.random.default_rng([seed, 12])
    out: KnowledgeSet = {}
    for robot in scenario.robots:
        rooms = scenario.zone_of(robot).rooms
        objects: dict[str, ObjectPresence] = {}
        for o in scenario.objects.values():
            if o.room not in rooms or rng.random() >= seen:
                continue
            mode = o.room if rng.random() < right or len(rooms) == 1 else \
                str(rng.choice([r for r in rooms if r != o.room]))
            row = {r: 0.1 / len(rooms) for r in rooms}
            row[mode] += 0.7
            objects[o.id] = ObjectPresence(marginal=0.1, presence=row)
        places = [Place(id=f"place{i + 1}", name=r, words={r: 1.0}) for i, r in enumerate(rooms)]
        out[robot] = RobotKnowledge(robot=robot, places=places, objects=objects,
                                    source={"kind": "synthetic (fleet benchmark)", "seed": seed})
    return out
