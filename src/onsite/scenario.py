"""Scenarios: the ground truth of a household (rooms, robots, objects, simulator settings).

Only the simulator, the observation generator and the benchmark scorer read a scenario's
ground truth (true rooms, placement classes). Planners see ``onsite.planning.view`` instead.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import cached_property
from importlib import resources
from pathlib import Path
from typing import Literal, TypeVar

import numpy as np
import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from onsite.errors import UsageError, first_problem
from onsite.execution.skills import Skill

Point = tuple[float, float]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Room(_Strict):
    """A room: id, shape in metres (rectangle or polygon) and the place words heard there."""

    id: str
    rect: tuple[float, float, float, float] | None = None
    polygon: list[Point] | None = None
    words: list[str] = Field(default_factory=list)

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
        x0, y0, x1, y1 = self.rect  # type: ignore[misc]
        return [(x0, y0), (x1, y0), (x1, y1), (x0, y1)]

    @property
    def centre(self) -> Point:
        """Centroid of the outline (vertex mean is enough for convex rooms)."""
        v = np.asarray(self.vertices)
        return float(v[:, 0].mean()), float(v[:, 1].mean())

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

    id: str
    rooms: list[str]
    doors: list[tuple[str, str]] = Field(default_factory=list)
    gather: str


class ZoneSpec(_Strict):
    """A zone as written in a file: rooms are definitions, or ids of rooms defined in another zone."""

    id: str
    rooms: list[Room | str]
    doors: list[tuple[str, str]] = Field(default_factory=list)
    gather: str


class RobotSpec(_Strict):
    """A robot: id, the zone it is confined to, its start room and its skills."""

    id: str
    zone: str
    start: str
    skills: list[Skill] = Field(default_factory=lambda: list(Skill))


class ObjectSpec(_Strict):
    """An object: detector label, true room, aliases and (benchmarks only) placement class."""

    id: str
    room: str
    aliases: list[str] = Field(default_factory=list)
    placement: Literal["commonsense", "hard"] | None = None


class SimulatorSettings(_Strict):
    """Robot speed (m/s), skill durations (s) and failure probabilities per skill."""

    speed: float = Field(default=0.5, gt=0)
    durations: dict[Skill, float] = Field(
        default_factory=lambda: {
            Skill.NAVIGATION: 2.0,
            Skill.OBJECT_DETECTION: 3.0,
            Skill.PICK: 8.0,
            Skill.PLACE: 5.0,
        }
    )
    failure: dict[Skill, float] = Field(default_factory=dict)

    def failure_rate(self, skill: Skill) -> float:
        return self.failure.get(skill, 0.0)


class LearningSettings(_Strict):
    """How the observation generator imitates the paper's learning sessions."""

    visits_per_room: int = Field(default=30, ge=1)
    words_per_session: tuple[int, int] = (1, 3)
    noise_words: list[str] = Field(default_factory=lambda: ["here", "this", "room", "place"])
    noise_word_rate: float = Field(default=0.2, ge=0, le=1)
    miss_rate: float = Field(default=0.2, ge=0, le=1)
    false_positive_rate: float = Field(default=0.02, ge=0, le=1)


class ScenarioFile(_Strict):
    """The file format (see docs/scenario-format.md)."""

    name: str
    description: str = ""
    zones: list[ZoneSpec]
    robots: list[RobotSpec]
    objects: list[ObjectSpec]
    simulator: SimulatorSettings = Field(default_factory=SimulatorSettings)
    learning: LearningSettings = Field(default_factory=LearningSettings)


class Scenario(BaseModel):
    """A validated household: rooms by id, zones, robots, objects and settings."""

    model_config = ConfigDict(frozen=True, arbitrary_types_allowed=True)

    name: str
    description: str
    rooms: dict[str, Room]
    zones: dict[str, Zone]
    robots: dict[str, RobotSpec]
    objects: dict[str, ObjectSpec]
    simulator: SimulatorSettings
    learning: LearningSettings
    source: str = ""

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


def builtin_scenarios() -> list[str]:
    """Names of the scenarios shipped with onsite."""
    folder = resources.files("onsite") / "scenarios"
    return sorted(p.name[: -len(".yaml")] for p in folder.iterdir() if p.name.endswith(".yaml"))


def load_scenario(name_or_path: str | Path) -> Scenario:
    """Load a built-in scenario by name, or a YAML file by path, and validate it."""
    text, source = _read(str(name_or_path))
    try:
        raw = yaml.safe_load(text)
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        line = f":{mark.line + 1}" if mark is not None else ""
        raise UsageError(f"{source}{line}: not valid YAML ({getattr(err, 'problem', err)})") from err
    if not isinstance(raw, dict):
        raise UsageError(f"{source}: a scenario file is a YAML mapping with zones, robots, objects")
    try:
        spec = ScenarioFile.model_validate(raw)
    except ValidationError as err:
        where, msg = first_problem(err)
        raise UsageError(f"{source}: {where}: {msg}") from err
    return _build(spec, source)


def _read(name_or_path: str) -> tuple[str, str]:
    if name_or_path in builtin_scenarios():
        path = resources.files("onsite") / "scenarios" / f"{name_or_path}.yaml"
        return path.read_text(), f"{name_or_path}.yaml"
    p = Path(name_or_path)
    if not p.is_file():
        known = ", ".join(builtin_scenarios())
        raise UsageError(f"unknown scenario {name_or_path!r}: give a YAML file or one of {known}")
    return p.read_text(), str(p)


def _build(spec: ScenarioFile, source: str) -> Scenario:
    def fail(msg: str) -> UsageError:
        return UsageError(f"{source}: {msg}")

    rooms: dict[str, Room] = {}
    for z in spec.zones:
        for r in z.rooms:
            if isinstance(r, Room):
                if r.id in rooms:
                    raise fail(f"zones.{z.id}: room {r.id!r} defined twice; define it once and "
                               f"list its id in the other zone")
                rooms[r.id] = r
    zones: dict[str, Zone] = {}
    for z in spec.zones:
        if z.id in zones:
            raise fail(f"zones: duplicate zone id {z.id!r}")
        ids = [r.id if isinstance(r, Room) else r for r in z.rooms]
        for rid in ids:
            if rid not in rooms:
                raise fail(f"zones.{z.id}.rooms: unknown room {rid!r}; define it in some zone")
        for a, b in z.doors:
            for end in (a, b):
                if end not in ids:
                    raise fail(f"zones.{z.id}.doors: [{a}, {b}] names {end!r}, not a room of "
                               f"zone {z.id}; use one of {', '.join(ids)}")
        if z.gather not in ids:
            raise fail(f"zones.{z.id}.gather: {z.gather!r} is not a room of zone {z.id}")
        zones[z.id] = Zone(id=z.id, rooms=ids, doors=list(z.doors), gather=z.gather)
    robots = _index(spec.robots, "robots", fail)
    for rb in robots.values():
        if rb.zone not in zones:
            raise fail(f"robots.{rb.id}.zone: unknown zone {rb.zone!r}; use one of {', '.join(zones)}")
        if rb.start not in zones[rb.zone].rooms:
            raise fail(f"robots.{rb.id}.start: {rb.start!r} is not a room of zone {rb.zone}")
    objects = _index(spec.objects, "objects", fail)
    for o in objects.values():
        if o.room not in rooms:
            raise fail(f"objects.{o.id}.room: unknown room {o.room!r}; use a room id of some zone")
    return Scenario(name=spec.name, description=spec.description, rooms=rooms, zones=zones,
                    robots=robots, objects=objects, simulator=spec.simulator,
                    learning=spec.learning, source=source)


T = TypeVar("T", RobotSpec, ObjectSpec)


def _index(items: list[T], what: str, fail: Callable[[str], UsageError]) -> dict[str, T]:
    out: dict[str, T] = {}
    for item in items:
        if item.id in out:
            raise fail(f"{what}: duplicate id {item.id!r}")
        out[item.id] = item
    return out
