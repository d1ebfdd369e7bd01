"""The site: what robots and planners may know of a household.

Rooms and their shapes, zones with doors and gather rooms, robots with their skills and start
rooms, and the object labels with their aliases. No object's true room, placement class or
simulator setting is here: those are the scenario's truth (``onsite.scenario``), which only the
simulator, the observation generator and the benchmark scorer read.
"""

from __future__ import annotations

import math
from functools import cached_property
from typing import Annotated

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, model_validator

from onsite.core.skills import Pose, Skill
from onsite.limits import MAX_POLYGON_POINTS, MAX_WORDS, Coordinate, Id, Probability, Speed, Word

Point = tuple[float, float]
MAX_CAPACITY = 100


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class RoomPose(_Strict):
    """Where a robot drives to in a room, as a scenario file gives it: x, y (m), yaw (rad)."""

    x: Coordinate
    y: Coordinate
    yaw: Annotated[float, Field(ge=-2 * math.pi, le=2 * math.pi, allow_inf_nan=False, strict=True)] = 0.0


class Room(_Strict):
    """A room: id, shape in metres (rectangle or polygon), the place words heard there, and
    optionally the pose a robot drives to (else its centre)."""

    id: Id
    rect: tuple[Coordinate, Coordinate, Coordinate, Coordinate] | None = None
    polygon: list[tuple[Coordinate, Coordinate]] | None = Field(default=None,
                                                                max_length=MAX_POLYGON_POINTS)
    words: list[Word] = Field(default_factory=list, max_length=MAX_WORDS)
    pose: RoomPose | None = None

    @model_validator(mode="after")
    def _one_shape(self) -> Room:
        if (self.rect is None) == (self.polygon is None):
            raise ValueError(f"room {self.id!r}: give exactly one of rect [x0, y0, x1, y1] or polygon")
        if self.polygon is not None and len(self.polygon) < 3:
            raise ValueError(f"room {self.id!r}: a polygon needs at least 3 points")
        if self.rect is not None and not (self.rect[0] < self.rect[2] and self.rect[1] < self.rect[3]):
            raise ValueError(f"room {self.id!r}: rect must be [x0, y0, x1, y1] with x0 < x1, y0 < y1")
        return self

    @property
    def vertices(self) -> list[Point]:
        """The outline as a polygon."""
        if self.polygon is not None:
            return list(self.polygon)
        assert self.rect is not None  # the validator gives a room exactly one shape
        x0, y0, x1, y1 = self.rect
        return [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]

    @property
    def centre(self) -> Point:
        """Centroid of the outline (vertex mean is enough for convex rooms)."""
        v = np.asarray(self.vertices)
        return float(v[:, 0].mean()), float(v[:, 1].mean())

    @property
    def navigation_pose(self) -> Pose:
        """Where a robot drives to reach this room: its ``pose``, else its centre (yaw 0)."""
        if self.pose is not None:
            return Pose(x=self.pose.x, y=self.pose.y, yaw=self.pose.yaw)
        x, y = self.centre
        return Pose(x=x, y=y)

    def contains(self, x: float, y: float) -> bool:
        """Point-in-polygon by ray casting."""
        inside = False
        pts = self.vertices
        for (x1, y1), (x2, y2) in zip(pts, pts[1:] + pts[:1], strict=True):
            if (y1 > y) != (y2 > y) and x < x1 + (y - y1) * (x2 - x1) / (y2 - y1):
                inside = not inside
        return inside

    @property
    def name_word(self) -> str:
        """The word that names this room (its id)."""
        return self.id


class Zone(_Strict):
    """An area a robot is confined to: its rooms (in visiting order), doors and gather room."""

    id: Id
    rooms: list[str]
    doors: list[tuple[str, str]] = Field(default_factory=list)
    gather: str


class RobotSpec(_Strict):
    """A robot: id, the zone it is confined to, its start room and its skills.

    ``speed`` (m/s) overrides the simulator's; ``capacity`` is how many objects it holds at
    once; ``failure`` is how often each skill fails as the robot reports it (None: unknown, the
    planner assumes its stated defaults). A robot without ``pick`` can still search: it is a scout.
    """

    id: Id
    zone: str
    start: str
    skills: list[Skill] = Field(default_factory=lambda: list(Skill))
    speed: Speed | None = None
    capacity: int = Field(default=1, ge=1, le=MAX_CAPACITY, strict=True)
    failure: dict[Skill, Probability] | None = None


class Site(BaseModel):
    """The known side of a household: rooms by id, zones, robots and object labels."""

    model_config = ConfigDict(frozen=True)

    name: str
    description: str = ""
    rooms: dict[str, Room]
    zones: dict[str, Zone]
    robots: dict[str, RobotSpec]
    labels: dict[str, list[str]] = Field(default_factory=dict)

    def zone_of(self, robot: str) -> Zone:
        return self.zones[self.robots[robot].zone]

    def rooms_of(self, robot: str) -> list[Room]:
        """The rooms of a robot's zone, in the zone's order."""
        return [self.rooms[r] for r in self.zone_of(robot).rooms]

    def zones_holding(self, room: str) -> list[str]:
        return [z.id for z in self.zones.values() if room in z.rooms]

    def robots_reaching(self, room: str) -> list[str]:
        """Robots whose zone holds ``room`` (the ones that can retrieve an object there)."""
        return [r.id for r in self.robots.values() if room in self.zones[r.zone].rooms]

    @cached_property
    def place_words(self) -> list[str]:
        """Every place word of every room (the observation vocabulary)."""
        seen: dict[str, None] = {}
        for room in self.rooms.values():
            for w in [room.name_word, *room.words]:
                seen.setdefault(w, None)
        return list(seen)
