"""Skills, skill calls and their outcomes: the vocabulary shared by planners and robots."""

from __future__ import annotations

import math
from enum import StrEnum

from pydantic import BaseModel, ConfigDict, field_validator


class Skill(StrEnum):
    """The paper's skill set; nothing outside it is ever executed."""

    NAVIGATION = "navigation"
    OBJECT_DETECTION = "object_detection"
    PICK = "pick"
    PLACE = "place"


RETRIEVAL_SKILLS: frozenset[Skill] = frozenset(Skill)


class Status(StrEnum):
    """What a skill returns, as in the paper's dialogue."""

    SUCCEEDED = "succeeded"
    FAILED = "failed"


class Pose(BaseModel):
    """A planar pose on a robot's map: position in metres, heading in radians."""

    model_config = ConfigDict(frozen=True)

    x: float
    y: float
    yaw: float = 0.0
    frame: str = "map"

    @field_validator("x", "y", "yaw")
    @classmethod
    def _finite(cls, value: float) -> float:
        if not math.isfinite(value):
            raise ValueError("must be a finite number")
        return value


class SkillCall(BaseModel):
    """One skill with its argument (a place name or an object label), and for navigation the
    target pose when one is known."""

    skill: Skill
    argument: str
    pose: Pose | None = None

    def __str__(self) -> str:
        return f"{self.skill.value} ({self.argument})"


class Outcome(BaseModel):
    """The result of one skill call: status, a reason on failure, and how long it took."""

    status: Status
    reason: str | None = None
    duration: float = 0.0
    halted: bool = False

    @property
    def ok(self) -> bool:
        return self.status is Status.SUCCEEDED

    @classmethod
    def success(cls, duration: float = 0.0) -> Outcome:
        return cls(status=Status.SUCCEEDED, duration=duration)

    @classmethod
    def failure(cls, reason: str, duration: float = 0.0, halted: bool = False) -> Outcome:
        return cls(status=Status.FAILED, reason=reason, duration=duration, halted=halted)

    def feedback(self) -> str:
        """The user turn of the paper's dialogue: ``succeeded`` or ``failed (reason)``."""
        return "succeeded" if self.ok else f"failed ({self.reason})"
