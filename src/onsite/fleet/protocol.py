"""The fleet's key expressions and JSON messages (pydantic models reusing the library's models).

Every key lives under ``onsite/<fleet>/``, so two fleets on one network never see each other:

    onsite/<fleet>/robot/<id>/alive       liveliness token of a robot process
    onsite/<fleet>/robot/<id>/info        queryable: RobotInfo (skills, places, map, start, gather)
    onsite/<fleet>/robot/<id>/knowledge   queryable: the robot's RobotKnowledge
    onsite/<fleet>/robot/<id>/skills      queryable: list of skill ids
    onsite/<fleet>/robot/<id>/places      queryable: list of place names
    onsite/<fleet>/robot/<id>/map         queryable: RobotMap
    onsite/<fleet>/robot/<id>/start       queryable: the start room (JSON string)
    onsite/<fleet>/robot/<id>/gather      queryable: the gather room (JSON string)
    onsite/<fleet>/robot/<id>/status      queryable: RobotStatus (idle or the current step)
    onsite/<fleet>/robot/<id>/execute     queryable: ExecuteRequest -> ExecuteReply
    onsite/<fleet>/robot/<id>/cancel      subscriber: CancelRequest
    onsite/<fleet>/robot/<id>/events      publisher: StepEvent (started, progress, finished)
    onsite/<fleet>/world/alive            liveliness token of the world process
    onsite/<fleet>/world/act              queryable: ActRequest -> Outcome (simulated seconds)
    onsite/<fleet>/world/state            queryable: WorldState (ground truth, for tests and tools)
"""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, Field

from onsite.core.skills import Outcome, Skill, SkillCall
from onsite.site import RobotSpec, Room, Zone

ROBOT_QUERIES = ("info", "knowledge", "skills", "places", "map", "start", "gather", "status")


def robot_key(fleet: str, robot: str, leaf: str) -> str:
    """``onsite/<fleet>/robot/<robot>/<leaf>``; ``robot="*"`` matches every robot."""
    return f"onsite/{fleet}/robot/{robot}/{leaf}"


def world_key(fleet: str, leaf: str) -> str:
    """``onsite/<fleet>/world/<leaf>``."""
    return f"onsite/{fleet}/world/{leaf}"


def robot_of(key: str) -> str:
    """The robot id in a robot key (``onsite/f/robot/<id>/...``)."""
    parts = key.split("/")
    return parts[3] if len(parts) > 3 and parts[2] == "robot" else ""


class RobotMap(BaseModel):
    """A robot's map of its zone: the zone (rooms, doors, gather room) and the rooms' shapes."""

    zone: Zone
    rooms: list[Room]


class RobotInfo(BaseModel):
    """What a robot tells about itself (everything but its knowledge), in one answer.

    ``expected`` bounds each skill's wall-clock duration (seconds), for the coordinator's
    deadlines; ``labels`` are the object labels (with aliases) its detector knows.
    """

    robot: str
    site: str
    spec: RobotSpec
    zone: Zone
    rooms: list[Room]
    places: list[str]
    labels: dict[str, list[str]] = Field(default_factory=dict)
    expected: dict[Skill, float] = Field(default_factory=dict)
    backend: str = ""
    time_scale: float = 1.0
    pid: int = 0

    @property
    def skills(self) -> list[Skill]:
        return list(self.spec.skills)


class RobotStatus(BaseModel):
    """Idle, or the call in progress with its start (seconds since the robot process started)."""

    robot: str
    busy: bool = False
    call: SkillCall | None = None
    since: float | None = None
    calls: int = 0


class ExecuteRequest(BaseModel):
    """Run one skill call; ``id`` ties the reply and the step events to the request."""

    id: str
    call: SkillCall


class ExecuteReply(BaseModel):
    """The final outcome of one call, with the robot's own wall-clock start and end."""

    id: str
    outcome: Outcome
    started: float
    ended: float


class CancelRequest(BaseModel):
    """Abort the call ``id`` if it is still running (its deadline passed on the coordinator)."""

    id: str
    reason: str = "deadline passed"


Phase = Literal["started", "progress", "finished"]


class StepEvent(BaseModel):
    """A robot's step as it happens: started, progress (fraction done), finished (outcome)."""

    robot: str
    id: str
    call: SkillCall
    phase: Phase
    progress: float = 0.0
    outcome: Outcome | None = None
    time: float


class ActRequest(BaseModel):
    """A robot process acting on the simulated world."""

    robot: str
    call: SkillCall


class WorldState(BaseModel):
    """The world's ground truth: where each object is (a room or ``carried by R``), delivered."""

    scenario: str
    location: dict[str, str]
    delivered: list[str]
    calls: dict[str, int] = Field(default_factory=dict)
