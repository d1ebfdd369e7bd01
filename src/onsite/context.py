"""What a planner may see: robots' skills, maps and on-site knowledge, and object labels.

This is the knowledge boundary. ``planning_view`` takes a ``Site`` (what robots may know) and
never a scenario, so no true room or placement class can reach a planner.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from onsite.core.skills import RETRIEVAL_SKILLS, Pose, Skill, SkillCall
from onsite.knowledge import KnowledgeSet, RobotKnowledge
from onsite.maps import ZoneMap
from onsite.site import Site


@dataclass(frozen=True)
class RobotView:
    """One robot as its planner knows it."""

    id: str
    skills: frozenset[Skill]
    knowledge: RobotKnowledge
    map: ZoneMap
    start: str
    gather: str
    speed: float | None = None
    capacity: int = 1
    failure: Mapping[Skill, float] | None = None

    @property
    def can_retrieve(self) -> bool:
        """Has every skill a retrieval subtask needs."""
        return self.skills >= RETRIEVAL_SKILLS

    @property
    def places(self) -> list[str]:
        return self.knowledge.place_names()

    def pose_of(self, place: str) -> Pose | None:
        """Where to drive for ``place``: its learned pose, else its room's on the map."""
        return self.knowledge.pose_of(place) or self.map.pose(place)

    def navigation(self, place: str) -> SkillCall:
        """The navigation call to ``place``, carrying its target pose when one is known."""
        return SkillCall(skill=Skill.NAVIGATION, argument=place, pose=self.pose_of(place))


@dataclass(frozen=True)
class PlanningContext:
    """Everything the planners may use: robots by id and the known labels with aliases."""

    robots: dict[str, RobotView]
    labels: dict[str, list[str]]
    excluded: frozenset[str] = field(default_factory=frozenset)

    def active(self) -> dict[str, RobotView]:
        """Robots that can take subtasks now (not halted, able to retrieve)."""
        return {r: v for r, v in self.robots.items() if r not in self.excluded and v.can_retrieve}

    def without(self, robot: str) -> PlanningContext:
        """The same context with ``robot`` out of service (for reallocation)."""
        return PlanningContext(self.robots, self.labels, self.excluded | {robot})


def planning_view(site: Site, knowledge: KnowledgeSet) -> PlanningContext:
    """Build the planners' view from the site (no ground truth by construction) and knowledge."""
    robots = {
        r.id: RobotView(
            id=r.id,
            skills=frozenset(r.skills),
            knowledge=knowledge[r.id],
            map=ZoneMap.for_robot(site, r.id),
            start=r.start,
            gather=site.zones[r.zone].gather,
            speed=r.speed,
            capacity=r.capacity,
            failure=r.failure,
        )
        for r in site.robots.values()
    }
    return PlanningContext(robots=robots, labels={o: list(a) for o, a in site.labels.items()})
