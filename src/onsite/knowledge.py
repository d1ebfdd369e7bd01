"""On-site knowledge of one robot: its places, their place words, and object-presence tables.

This is all a planner may know about a robot's area. It is learned from the robot's own
observations (``onsite.spatial_concepts``) or loaded from a file; it never contains a
scenario's ground truth.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from pydantic import BaseModel, Field, ValidationError, field_validator

from onsite.errors import UsageError, first_problem


class Place(BaseModel):
    """A region of the robot's map, named by its most likely place word."""

    id: str
    name: str
    words: dict[str, float] = Field(default_factory=dict)
    mean: list[float] | None = None
    covariance: list[list[float]] | None = None


class ObjectPresence(BaseModel):
    """Where one object is likely to be: P(place | object) and the area's overall association."""

    marginal: float = Field(ge=0.0)
    presence: dict[str, float]

    @field_validator("presence")
    @classmethod
    def _normalised(cls, value: dict[str, float]) -> dict[str, float]:
        total = sum(value.values())
        if not value or total <= 0 or any(p < 0 for p in value.values()):
            raise ValueError("presence needs at least one place with a non-negative probability")
        return {k: v / total for k, v in value.items()}


class RobotKnowledge(BaseModel):
    """One robot's on-site knowledge: places, place vocabulary and the object-presence table."""

    robot: str
    places: list[Place]
    objects: dict[str, ObjectPresence] = Field(default_factory=dict)
    source: dict[str, Any] = Field(default_factory=dict)

    def place_names(self) -> list[str]:
        """Place names in the order of the robot's table columns."""
        return [p.name for p in self.places]

    def knows(self, obj: str) -> bool:
        """Whether the robot has ever seen ``obj`` (unseen objects are unknown, not uniform)."""
        return obj in self.objects

    def ranked_places(self, obj: str) -> list[tuple[str, float]]:
        """The robot's places for ``obj``, most likely first; empty if the object is unknown."""
        if obj not in self.objects:
            return []
        presence = self.objects[obj].presence
        return sorted(presence.items(), key=lambda kv: -kv[1])


KnowledgeSet = dict[str, RobotKnowledge]


def load_knowledge_file(path: Path) -> KnowledgeSet:
    """Read one robot's JSON, or a ``{robot_id: knowledge}`` JSON, into a knowledge set."""
    try:
        data = json.loads(path.read_text())
    except FileNotFoundError as err:
        raise UsageError(f"{path}: no such knowledge file; give a JSON file or a folder") from err
    except json.JSONDecodeError as err:
        raise UsageError(f"{path}:{err.lineno}: not valid JSON ({err.msg})") from err
    items = [data] if isinstance(data, dict) and "robot" in data else None
    if items is None and isinstance(data, dict):
        items = list(data.values())
    if not isinstance(items, list):
        raise UsageError(f"{path}: expected a knowledge object or {{robot_id: knowledge}}")
    out: KnowledgeSet = {}
    for item in items:
        try:
            k = RobotKnowledge.model_validate(item)
        except ValidationError as err:
            where, msg = first_problem(err)
            raise UsageError(f"{path}: {where}: {msg}") from err
        out[k.robot] = k
    return out


def load_knowledge_path(path: Path) -> KnowledgeSet:
    """Load a knowledge file, or every ``*.json`` in a folder (one robot each)."""
    if path.is_dir():
        out: KnowledgeSet = {}
        files = sorted(path.glob("*.json"))
        if not files:
            raise UsageError(f"{path}: folder holds no *.json knowledge files")
        for f in files:
            out.update(load_knowledge_file(f))
        return out
    return load_knowledge_file(path)


def save_knowledge(knowledge: KnowledgeSet, folder: Path) -> list[Path]:
    """Write one ``ROBOT.json`` per robot into ``folder``; returns the paths written."""
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for robot, k in knowledge.items():
        p = folder / f"{robot}.json"
        p.write_text(k.model_dump_json(indent=2))
        paths.append(p)
    return paths
