"""On-site knowledge of one robot: its places, their place words, and object-presence tables.

This is all a planner may know about a robot's area. It is learned from the robot's own
observations (``onsite.spatial_concepts``) or loaded from a file; it never contains a
scenario's ground truth. Every number is finite and every probability lies in [0, 1]; files
are bounded in size and in the number of robots, places, objects and words.
"""

from __future__ import annotations

import hashlib
import json
import re
from pathlib import Path
from typing import Annotated, Any

from pydantic import (
    AfterValidator,
    BaseModel,
    Field,
    ValidationError,
    field_validator,
    model_validator,
)

from onsite.core.skills import Pose
from onsite.errors import UsageError, first_problem
from onsite.files import write_atomic
from onsite.limits import MAX_COORDINATE, Probability, check_shape, one_line, read_text_file
from onsite.limits import parse_json as parse_json  # where observation and truth files find it

MAX_FILE_BYTES = 16_000_000
MAX_ROBOTS, MAX_PLACES, MAX_OBJECTS, MAX_WORDS = 1_000, 500, 10_000, 1_000
MAX_NAME = 200
MAX_SPOTS = 1_000  # regions of one place
MAX_VALUES = MAX_FILE_BYTES // 4
"""Values (keys counted) a knowledge file holds at most: JSON has no aliases, so its size bounds
them already; a file of 500 places and their presence rows needs millions (a scenario's
``limits.MAX_NODES`` would refuse it)."""
COORDINATE_LIMIT = MAX_COORDINATE


def _encodable(text: str) -> str:
    """Reject lone surrogates: every name must be writable as UTF-8."""
    try:
        text.encode("utf-8")
    except UnicodeEncodeError as err:
        raise ValueError("text must be valid Unicode (no lone surrogates)") from err
    return text


Name = Annotated[str, Field(min_length=1, max_length=MAX_NAME), AfterValidator(_encodable)]
Coordinate = Annotated[float, Field(ge=-COORDINATE_LIMIT, le=COORDINATE_LIMIT, allow_inf_nan=False,
                                    strict=True)]
MAX_COVARIANCE = (2 * COORDINATE_LIMIT) ** 2
"""The largest entry of a place's covariance (map units squared): a region as wide as the map."""
Covariance = Annotated[float, Field(ge=-MAX_COVARIANCE, le=MAX_COVARIANCE, allow_inf_nan=False,
                                    strict=True)]


class Place(BaseModel):
    """A region of the robot's map, named by its most likely place word.

    ``mean`` and ``covariance`` are the place's Gaussian in the log's map units (one region's,
    or the moment-matched mixture of the regions one name merged); ``pose`` is where to drive
    to, in metres on the robot's map: the mean of its heaviest region; ``poses`` are the means
    of all its regions, heaviest first. A file without ``pose`` takes it from ``mean``.
    """

    id: Name
    name: Name
    words: dict[Name, Probability] = Field(default_factory=dict, max_length=MAX_WORDS)
    mean: list[Coordinate] | None = Field(default=None, min_length=2, max_length=2)
    covariance: list[Annotated[list[Covariance], Field(min_length=2, max_length=2)]] | None = (
        Field(default=None, min_length=2, max_length=2)
    )
    pose: Pose | None = None
    poses: list[Pose] = Field(default_factory=list, max_length=MAX_SPOTS)

    @model_validator(mode="after")
    def _default_pose(self) -> Place:
        """An older file's place: its pose is its mean (map units read as metres)."""
        if self.pose is None and self.poses:
            self.pose = self.poses[0]
        if self.pose is None and self.mean is not None:
            self.pose = Pose(x=self.mean[0], y=self.mean[1])
        if not self.poses and self.pose is not None:
            self.poses = [self.pose]
        return self


class ObjectPresence(BaseModel):
    """Where one object is likely to be: P(place | object) and the area's overall association."""

    marginal: Probability
    presence: dict[Name, Probability] = Field(max_length=MAX_PLACES)

    @field_validator("presence")
    @classmethod
    def _normalised(cls, value: dict[str, float]) -> dict[str, float]:
        total = sum(value.values())
        if not value or total <= 0:
            raise ValueError("presence needs at least one place with a positive probability")
        if abs(total - 1.0) <= 1e-12:  # already normalised: a JSON round trip keeps the bits
            return value
        return {k: v / total for k, v in value.items()}


class RobotKnowledge(BaseModel):
    """One robot's on-site knowledge: places, place vocabulary and the object-presence table."""

    robot: Name
    places: list[Place] = Field(max_length=MAX_PLACES)
    objects: dict[Name, ObjectPresence] = Field(default_factory=dict, max_length=MAX_OBJECTS)
    source: dict[str, Any] = Field(default_factory=dict)

    @model_validator(mode="after")
    def _presence_names_places(self) -> RobotKnowledge:
        names = self.place_names()
        if len(set(names)) != len(names):
            raise ValueError(f"place names must be unique (got {', '.join(names)})")
        for obj, row in self.objects.items():
            extra = [p for p in row.presence if p not in names]
            if extra:
                raise ValueError(f"objects.{obj}.presence: {extra[0]!r} is not one of the "
                                 f"robot's places ({', '.join(names) or 'none'})")
        return self

    def place_names(self) -> list[str]:
        """Place names in the order of the robot's table columns."""
        return [p.name for p in self.places]

    def pose_of(self, place: str) -> Pose | None:
        """Where the robot drives to reach ``place`` (None: a place it has no pose for)."""
        return next((p.pose for p in self.places if p.name == place), None)

    def knows(self, obj: str) -> bool:
        """Whether the robot has ever seen ``obj`` (unseen objects are unknown, not uniform)."""
        return obj in self.objects

    def ranked_places(self, obj: str) -> list[tuple[str, float]]:
        """The robot's places for ``obj``, most likely first; empty if the object is unknown."""
        if obj not in self.objects:
            return []
        presence = self.objects[obj].presence
        return sorted(presence.items(), key=lambda kv: -kv[1])

    def to_json(self, indent: int | None = 2) -> str:
        """Strict JSON (no NaN or Infinity)."""
        return json.dumps(self.model_dump(mode="json"), indent=indent, allow_nan=False)


KnowledgeSet = dict[str, RobotKnowledge]


def file_stem(text: str, limit: int = 64) -> str:
    """``text`` as a safe file-name stem: word characters, ``.`` and ``-`` only, no leading dot.

    A changed or shortened name gets a short hash of the original, so two names never share
    a file.
    """
    stem = re.sub(r"[^\w.-]", "_", text)[:limit].lstrip(".") or "_"
    if stem != text:
        digest = hashlib.sha256(text.encode("utf-8", "surrogatepass")).hexdigest()[:8]
        stem = f"{stem}-{digest}"
    return stem


def load_knowledge_file(path: Path) -> KnowledgeSet:
    """Read one robot's JSON, or a ``{robot_id: knowledge}`` JSON, into a knowledge set."""
    data = parse_json(read_text_file(path, "knowledge file", MAX_FILE_BYTES), str(path))
    check_shape(data, str(path), max_nodes=MAX_VALUES)
    items = [data] if isinstance(data, dict) and "robot" in data else None
    if items is None and isinstance(data, dict):
        items = list(data.values())
    if not isinstance(items, list):
        raise UsageError(f"{path}: expected a knowledge object or {{robot_id: knowledge}}")
    if len(items) > MAX_ROBOTS:
        raise UsageError(f"{path}: {len(items):,} robots; the limit is {MAX_ROBOTS:,} per file")
    out: KnowledgeSet = {}
    for item in items:
        k = _validate(item, path)
        out[k.robot] = k
    return out


def _validate(item: object, path: Path) -> RobotKnowledge:
    """One robot's knowledge, or a UsageError naming the robot and the field."""
    try:
        return RobotKnowledge.model_validate(item)
    except ValidationError as err:
        where, msg = first_problem(err)
        robot = item.get("robot") if isinstance(item, dict) else None
        who = f"robot {robot}: " if isinstance(robot, str) and len(robot) <= MAX_NAME else ""
        raise UsageError(one_line(f"{path}: {who}{where}: {msg}")) from err


def load_knowledge_path(path: Path) -> KnowledgeSet:
    """Load a knowledge file, or every ``*.json`` in a folder (one robot each)."""
    if path.is_dir():
        out: KnowledgeSet = {}
        files = sorted(path.glob("*.json"))
        if not files:
            raise UsageError(f"{path}: folder holds no *.json knowledge files")
        if len(files) > MAX_ROBOTS:
            raise UsageError(f"{path}: {len(files):,} files; the limit is {MAX_ROBOTS:,}")
        for f in files:
            out.update(load_knowledge_file(f))
        return out
    return load_knowledge_file(path)


def save_knowledge(knowledge: KnowledgeSet, folder: Path) -> list[Path]:
    """Write one ``ROBOT.json`` per robot into ``folder`` atomically; returns the paths written.

    File names are the robot ids made safe (``file_stem``); an unwritable folder is a UsageError.
    """
    paths = []
    try:
        folder.mkdir(parents=True, exist_ok=True)
        for robot, k in knowledge.items():
            paths.append(write_atomically(folder / f"{file_stem(robot)}.json", k.to_json()))
    except OSError as err:
        raise UsageError(f"{folder}: cannot write knowledge there ({err.strerror or err}); "
                         "give a writable folder") from err
    return paths


def write_atomically(path: Path, text: str) -> Path:
    """Write via a temporary file and a rename: never a partial file, never through a link."""
    return write_atomic(path, text, "knowledge")
