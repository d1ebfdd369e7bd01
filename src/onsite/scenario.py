"""Scenarios: a household's site (what robots may know) and its truth (what only the world knows).

A scenario file holds both. ``Scenario.site`` is the known side (``onsite.site``: rooms, zones,
robots, object labels); the rest is the truth: each object's room and placement class, simulator
and observation-generator settings. Only the simulator, the observation generator and the
benchmark scorer read the truth; planners get ``Scenario.site``, through ``onsite.context``.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from importlib import resources
from pathlib import Path
from typing import Annotated, Literal, TypeVar

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

from onsite import limits
from onsite.core.skills import Skill
from onsite.errors import UsageError, first_problem
from onsite.limits import Id, Probability, Seconds, Speed, Word
from onsite.site import Point, RobotSpec, Room, Site, Zone

__all__ = ["Point", "RobotSpec", "Room", "Scenario", "Site", "Zone", "load_scenario"]


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class ZoneSpec(_Strict):
    """A zone as written in a file: rooms are definitions, or ids of rooms defined in another zone."""

    id: Id
    rooms: list[Room | str] = Field(max_length=limits.MAX_ROOMS_PER_ZONE)
    doors: list[tuple[str, str]] = Field(default_factory=list, max_length=limits.MAX_DOORS_PER_ZONE)
    gather: str


class ObjectSpec(_Strict):
    """An object: detector label, true room, aliases and (benchmarks only) placement class."""

    id: Id
    room: str
    aliases: list[Word] = Field(default_factory=list, max_length=limits.MAX_WORDS)
    placement: Literal["commonsense", "hard"] | None = None


class SimulatorSettings(_Strict):
    """Robot speed (m/s), skill durations (s) and failure probabilities per skill."""

    speed: Speed = 0.5
    durations: dict[Skill, Seconds] = Field(
        default_factory=lambda: {
            Skill.NAVIGATION: 2.0,
            Skill.OBJECT_DETECTION: 3.0,
            Skill.PICK: 8.0,
            Skill.PLACE: 5.0,
        }
    )
    failure: dict[Skill, Probability] = Field(default_factory=dict)

    def failure_rate(self, skill: Skill) -> float:
        return self.failure.get(skill, 0.0)


_WordCount = Annotated[int, Field(ge=0, le=limits.MAX_WORDS_PER_SESSION), limits.WHOLE]


class LearningSettings(_Strict):
    """How the observation generator imitates the paper's learning sessions."""

    visits_per_room: Annotated[int, Field(ge=1, le=limits.MAX_VISITS_PER_ROOM), limits.WHOLE] = 30
    words_per_session: tuple[_WordCount, _WordCount] = (1, 3)
    noise_words: list[Word] = Field(default_factory=lambda: ["here", "this", "room", "place"],
                                   max_length=limits.MAX_WORDS)
    noise_word_rate: Probability = 0.2
    miss_rate: Probability = 0.2
    false_positive_rate: Probability = 0.02

    @field_validator("words_per_session")
    @classmethod
    def _ordered(cls, value: tuple[int, int]) -> tuple[int, int]:
        if value[0] > value[1]:
            raise ValueError(f"give [fewest, most] with fewest <= most, like [1, 3] (got {list(value)})")
        return value


class ScenarioFile(_Strict):
    """The file format (see docs/scenario-format.md)."""

    name: str
    description: str = ""
    zones: list[ZoneSpec] = Field(max_length=limits.MAX_ZONES)
    robots: list[RobotSpec] = Field(max_length=limits.MAX_ROBOTS)
    objects: list[ObjectSpec] = Field(max_length=limits.MAX_OBJECTS)
    simulator: SimulatorSettings = Field(default_factory=SimulatorSettings)
    learning: LearningSettings = Field(default_factory=LearningSettings)


class Scenario(BaseModel):
    """A validated household: the site robots may know, and the truth only the world knows."""

    model_config = ConfigDict(frozen=True)

    site: Site
    objects: dict[str, ObjectSpec]
    simulator: SimulatorSettings
    learning: LearningSettings
    source: str = ""

    @property
    def name(self) -> str:
        return self.site.name

    @property
    def description(self) -> str:
        return self.site.description

    @property
    def rooms(self) -> dict[str, Room]:
        return self.site.rooms

    @property
    def zones(self) -> dict[str, Zone]:
        return self.site.zones

    @property
    def robots(self) -> dict[str, RobotSpec]:
        return self.site.robots

    @property
    def place_words(self) -> list[str]:
        return self.site.place_words

    def zone_of(self, robot: str) -> Zone:
        return self.site.zone_of(robot)

    def rooms_of(self, robot: str) -> list[Room]:
        return self.site.rooms_of(robot)

    def zones_holding(self, room: str) -> list[str]:
        return self.site.zones_holding(room)

    def robots_reaching(self, room: str) -> list[str]:
        return self.site.robots_reaching(room)

    def reported_site(self) -> Site:
        """The site as the simulated robots report themselves: each robot's skill failure rates
        are the simulator's unless its spec states its own (the planner's reliabilities)."""
        robots = {r: spec if spec.failure is not None else spec.model_copy(update={
            "failure": {k: self.simulator.failure_rate(k) for k in Skill}})
            for r, spec in self.site.robots.items()}
        return self.site.model_copy(update={"robots": robots})


DEFAULT_SCENARIO = "paper_house"


def builtin_scenarios() -> list[str]:
    """Names of the scenarios shipped with onsite."""
    folder = resources.files("onsite") / "scenarios"
    return sorted(p.name[: -len(".yaml")] for p in folder.iterdir() if p.name.endswith(".yaml"))


def load_scenario(name_or_path: str | Path) -> Scenario:
    """Load a built-in scenario by name, or a YAML file by path, and validate it."""
    text, source = _read(str(name_or_path))
    raw = limits.parse_yaml(text, source)
    if not isinstance(raw, dict):
        raise UsageError(f"{source}: a scenario file is a YAML mapping with zones, robots, objects")
    limits.check_shape(raw, source)
    try:
        spec = ScenarioFile.model_validate(raw)
    except ValidationError as err:
        where, msg = first_problem(err)
        where = re.sub(r"\.function-\w+\[[^\]]*\]", "", where)  # the tag of the union's Room member
        raise UsageError(limits.one_line(f"{source}: {where}: {msg}")) from err
    return _build(spec, source)


def _read(name_or_path: str) -> tuple[str, str]:
    if name_or_path in builtin_scenarios():
        path = resources.files("onsite") / "scenarios" / f"{name_or_path}.yaml"
        return path.read_text(encoding="utf-8"), f"{name_or_path}.yaml"
    p = Path(name_or_path)
    if not p.is_file():
        known = ", ".join(builtin_scenarios())
        raise UsageError(limits.one_line(f"unknown scenario {name_or_path!r}: give a YAML file or "
                                         f"one of {known}"))
    return limits.read_text_file(p, "scenario file", limits.MAX_SCENARIO_BYTES), str(p)


def _build(spec: ScenarioFile, source: str) -> Scenario:
    def fail(msg: str) -> UsageError:
        return UsageError(limits.one_line(f"{source}: {msg}"))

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
        _check_sessions(z.id, len(ids), spec.learning.visits_per_room, fail)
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
    labels = {o.id: list(o.aliases) for o in objects.values()}
    site = Site(name=spec.name, description=spec.description, rooms=rooms, zones=zones,
                robots=robots, labels=labels)
    return Scenario(site=site, objects=objects, simulator=spec.simulator, learning=spec.learning,
                    source=source)


def _check_sessions(zone: str, rooms: int, visits: int, fail: Callable[[str], UsageError]) -> None:
    """A robot of ``zone`` learns from ``visits`` sessions in each of its ``rooms``: at most
    ``limits.MAX_LEARNED_SESSIONS`` in all (more take too long to learn)."""
    if rooms * visits > limits.MAX_LEARNED_SESSIONS:
        raise fail(f"learning.visits_per_room: {visits:,} visits to each of zone {zone}'s {rooms} "
                   f"rooms make {rooms * visits:,} learning sessions; a robot learns from at most "
                   f"{limits.MAX_LEARNED_SESSIONS:,}: give at most {limits.MAX_LEARNED_SESSIONS // rooms:,}")


T = TypeVar("T", RobotSpec, ObjectSpec)


def _index(items: list[T], what: str, fail: Callable[[str], UsageError]) -> dict[str, T]:
    out: dict[str, T] = {}
    for item in items:
        if item.id in out:
            raise fail(f"{what}: duplicate id {item.id!r}")
        out[item.id] = item
    return out
