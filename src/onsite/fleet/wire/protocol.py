"""The fleet's key expressions and JSON messages (pydantic models reusing the library's models).

Every key lives under ``onsite/<fleet>/``, so two fleets on one network never see each other:

    onsite/<fleet>/robot/<id>/alive/<inc> liveliness token of one incarnation of a robot process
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
    onsite/<fleet>/robot/<id>/fence       subscriber: an incarnation told to stop (a newer one lives)
    onsite/<fleet>/world/alive            liveliness token of the world process
    onsite/<fleet>/world/act              queryable: ActRequest -> ActReply (begin a call)
    onsite/<fleet>/world/done             subscriber: ActRequest (complete or abort a begun call)
    onsite/<fleet>/world/state            queryable: WorldState (ground truth, for tests and tools)

Every message carries ``wire`` (``WIRE_VERSION``); one of another version is refused where it is
read, in one line naming both versions.

Exactly once: every robot process is one *incarnation* (a random epoch in its liveliness key);
every call carries a unique id (uuid4 hex) and the incarnation it was sent to. A robot runs a
call id at most once and refuses calls for another incarnation; the world applies each call id
at most once, and only when the skill completes.
"""

from __future__ import annotations

from typing import Annotated, Literal

from pydantic import BaseModel, Field, model_validator

from onsite.core.skills import Outcome, Skill, SkillCall
from onsite.execution.backend import MAX_REMAINING
from onsite.site import RobotSpec, Room, Zone

WIRE_VERSION = 1
"""The version of the fleet's messages. A message of another version is refused where it is read,
in one line naming both; onsite's messages before versioning carried none: they are version 1."""


class Message(BaseModel):
    """A fleet message: it says its wire version, and reading one of another version fails."""

    wire: int = WIRE_VERSION

    @model_validator(mode="after")
    def _same_version(self) -> Message:
        if self.wire != WIRE_VERSION:
            raise ValueError(f"a message of fleet wire version {self.wire}; this onsite speaks "
                             f"version {WIRE_VERSION}: run one onsite version across the fleet")
        return self


ROBOT_QUERIES = ("info", "knowledge", "skills", "places", "map", "start", "gather", "status")


def fleet_key(fleet: str, rest: str = "**") -> str:
    """``onsite/<fleet>/<rest>``: every key of the fleet by default (the root of the others)."""
    return f"onsite/{fleet}/{rest}"


def robot_key(fleet: str, robot: str, leaf: str) -> str:
    """``onsite/<fleet>/robot/<robot>/<leaf>``; ``robot="*"`` matches every robot."""
    return fleet_key(fleet, f"robot/{robot}/{leaf}")


def world_key(fleet: str, leaf: str) -> str:
    """``onsite/<fleet>/world/<leaf>``."""
    return fleet_key(fleet, f"world/{leaf}")


def alive_key(fleet: str, robot: str, incarnation: str = "**") -> str:
    """The liveliness key of one incarnation of ``robot`` (``**``: any, and the old bare key)."""
    return robot_key(fleet, robot, f"alive/{incarnation}")


def incarnation_of(key: str) -> str:
    """The incarnation in a liveliness key (``.../alive/<inc>``), or "" for a bare ``alive``."""
    parts = key.split("/")
    return parts[5] if len(parts) > 5 and parts[4] == "alive" else ""


def new_incarnation() -> str:
    """A random epoch that sorts by start time: milliseconds since 1970 (hex) + 64 random bits."""
    import secrets
    import time

    return f"{int(time.time() * 1000):011x}{secrets.token_hex(8)}"


def new_call_id() -> str:
    """A unique, unguessable call id (a full uuid4 in hex)."""
    import uuid

    return uuid.uuid4().hex


def robot_of(key: str) -> str:
    """The robot id in a robot key (``onsite/f/robot/<id>/...``)."""
    parts = key.split("/")
    return parts[3] if len(parts) > 3 and parts[2] == "robot" else ""


class RobotMap(Message):
    """A robot's map of its zone: the zone (rooms, doors, gather room) and the rooms' shapes."""

    zone: Zone
    rooms: list[Room]


class RobotInfo(Message):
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
    incarnation: str = ""

    @property
    def skills(self) -> list[Skill]:
        return list(self.spec.skills)


Left = Annotated[float | None, Field(default=None, allow_inf_nan=False, ge=0.0, le=MAX_REMAINING)]
"""Seconds or metres still to go, as a robot says (None: it does not say)."""


class RobotStatus(Message):
    """Idle or the call in progress (its id, start in epoch seconds), where the robot is and what
    it holds (as its body last told), and which incarnation answers."""

    robot: str
    incarnation: str = ""
    busy: bool = False
    call: SkillCall | None = None
    call_id: str | None = None
    since: float | None = None
    calls: int = 0
    room: str | None = None
    holding: list[str] = Field(default_factory=list)
    remaining: Left = None
    """Seconds the call in progress has still to go, as the robot says (None: it does not)."""
    distance: Left = None
    """Metres the navigation in progress has still to go, as the robot says."""


class ExecuteRequest(Message):
    """Run one skill call: ``id`` (unique) ties the reply and the step events to the request;
    ``incarnation`` is the robot process it was sent to."""

    id: str
    call: SkillCall
    incarnation: str = ""


class ExecuteReply(Message):
    """The final outcome of one call, with the robot's own wall-clock start and end."""

    id: str
    outcome: Outcome
    started: float
    ended: float


class CancelRequest(Message):
    """Abort the call ``id`` if it is still running (its deadline passed on the coordinator)."""

    id: str
    reason: str = "deadline passed"


Phase = Literal["started", "progress", "finished"]


class StepEvent(Message):
    """A robot's step as it happens: started, progress (fraction done; seconds and metres left
    when the robot says, as Nav2's feedback does), finished (outcome)."""

    robot: str
    id: str
    call: SkillCall
    phase: Phase
    progress: float = 0.0
    remaining: Left = None
    distance: Left = None
    outcome: Outcome | None = None
    time: float


ActPhase = Literal["begin", "complete", "abort"]


class ActRequest(Message):
    """A robot process acting on the simulated world: ``begin`` a call (the outcome and its
    duration, nothing applied yet), ``complete`` it (its effect applied) or ``abort`` it."""

    robot: str
    call: SkillCall
    id: str = ""
    incarnation: str = ""
    phase: ActPhase = "begin"


class Body(BaseModel):
    """A simulated robot's body: where it is and what it holds."""

    room: str
    held: list[str] = Field(default_factory=list)
    incarnation: str = ""


class ActReply(Message):
    """The world's answer to an act: the outcome and the body after it."""

    outcome: Outcome
    body: Body | None = None


class WorldState(Message):
    """The world's ground truth: where each object is (a room or ``carried by R``), delivered,
    each robot's body, and per robot the calls begun and the calls applied."""

    scenario: str
    location: dict[str, str]
    delivered: list[str]
    calls: dict[str, int] = Field(default_factory=dict)
    applied: dict[str, int] = Field(default_factory=dict)
    bodies: dict[str, Body] = Field(default_factory=dict)
