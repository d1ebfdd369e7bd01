"""Efficiency references that read ground truth: the oracle and the single robot.

ONLY THE BENCHMARK MAY DO THIS. These planners take the scenario itself (true rooms of every
object), which no real planner may see; ``onsite.context`` is the boundary for those.
They exist to bound what on-site knowledge could achieve in the simulator.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace

from onsite.context import PlanningContext, RobotView
from onsite.knowledge import KnowledgeSet, ObjectPresence, Place, RobotKnowledge
from onsite.language import Usage
from onsite.planning.allocate.grounded import allocate_grounded
from onsite.planning.decompose.lexicon import Lexicon, decompose_by_lexicon
from onsite.planning.events import PlannerEvent
from onsite.planning.planners.base import Planner
from onsite.planning.sequence.grounded import GroundedSequencer, Sequencer
from onsite.planning.types import Allocation, Assignment, Decomposition, Subtask
from onsite.scenario import Scenario

NO_LLM = Usage().counts()


def truth_knowledge(scenario: Scenario) -> KnowledgeSet:
    """Knowledge that is certain and right: every object of a zone at its true room."""
    out: KnowledgeSet = {}
    for robot in scenario.robots:
        rooms = scenario.zone_of(robot).rooms
        places = [Place(id=r, name=r, words={r: 1.0}) for r in rooms]
        objects = {o.id: ObjectPresence(marginal=1.0, presence={o.room: 1.0})
                   for o in scenario.objects.values() if o.room in rooms}
        out[robot] = RobotKnowledge(robot=robot, places=places, objects=objects,
                                    source={"kind": "ground truth (benchmark oracle)"})
    return out


@dataclass
class OraclePlanner(Planner):
    """Knows every object's true room: allocates to a robot that can reach it, goes straight there."""

    scenario: Scenario
    seed: int = 0
    name: str = "oracle"
    events: list[PlannerEvent] = field(default_factory=list)
    _truth: KnowledgeSet = field(default_factory=dict)

    def __post_init__(self) -> None:
        self._truth = truth_knowledge(self.scenario)

    def decompose(self, instruction: str, ctx: PlanningContext) -> Decomposition:
        return decompose_by_lexicon(instruction, Lexicon(ctx.labels))

    def allocate(self, subtasks: list[Subtask], ctx: PlanningContext) -> Allocation:
        truth = {r: replace(v, knowledge=self._truth[r]) for r, v in ctx.robots.items()}
        return allocate_grounded(subtasks, PlanningContext(truth, ctx.labels, ctx.excluded))

    def sequencer(self, view: RobotView, ctx: PlanningContext) -> Sequencer:
        return GroundedSequencer(replace(view, knowledge=self._truth[view.id]))

    def llm_usage(self) -> dict[str, int]:
        return dict(NO_LLM)


@dataclass
class SingleRobotPlanner(Planner):
    """One robot does every subtask it can reach (true rooms); the rest stay undone.

    The robot is the one that can reach the most targets (ties: scenario order); it searches
    with its own on-site knowledge, like the grounded planner.
    """

    scenario: Scenario
    seed: int = 0
    name: str = "single_robot"
    events: list[PlannerEvent] = field(default_factory=list)

    def decompose(self, instruction: str, ctx: PlanningContext) -> Decomposition:
        return decompose_by_lexicon(instruction, Lexicon(ctx.labels))

    def allocate(self, subtasks: list[Subtask], ctx: PlanningContext) -> Allocation:
        robots = list(ctx.active())
        if not robots:
            return {}
        reach = {r: [st for st in subtasks if self._reaches(r, st.object)] for r in robots}
        best = max(robots, key=lambda r: len(reach[r]))
        return {st.id: Assignment(robot=best, reason=f"single robot: {best} does all it can reach")
                for st in reach[best]}

    def sequencer(self, view: RobotView, ctx: PlanningContext) -> Sequencer:
        return GroundedSequencer(view)

    def llm_usage(self) -> dict[str, int]:
        return dict(NO_LLM)

    def _reaches(self, robot: str, obj: str) -> bool:
        spec = self.scenario.objects.get(obj)
        return spec is not None and robot in self.scenario.robots_reaching(spec.room)
