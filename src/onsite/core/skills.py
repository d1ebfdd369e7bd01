"""Skills, skill calls and their outcomes: the vocabulary shared by planners and robots."""

from __future__ import annotations

import math
from enum import StrEnum

from pydantic import BaseModel, ConfigDict, field_validator, model_validator

from onsite.core.numbers import MAX_DURATION, Angle, Coordinate, Seconds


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

    x: Coordinate
    y: Coordinate
    yaw: Angle = 0.0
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


class OutcomeKind(StrEnum):
    """Why a call ended as it did: what the executor and the fleet act on (the reason is for
    people). Every kind but ``succeeded`` is a failed call."""

    SUCCEEDED = "succeeded"
    FAILED = "failed"
    """The skill ran and failed (not detected, grasp failed, blocked)."""
    CANCELLED = "cancelled"
    """Aborted on request (a deadline, the coordinator)."""
    INTERRUPTED = "interrupted"
    """The run was stopped (a signal, its caller)."""
    TIMED_OUT = "timed_out"
    """No answer within the call's deadline."""
    HALTED = "halted"
    """The robot stopped working (emergency stop, its driver gone)."""
    LOST = "lost"
    """The robot's process is gone (its liveliness dropped, or no answer)."""
    STALLED = "stalled"
    """The robot went silent mid-skill (heartbeats missed)."""
    FENCED = "fenced"
    """The call reached a robot process that was replaced, or was meant for another one."""
    BUSY = "busy"
    """The robot was running another call."""
    HANDS_FULL = "hands_full"
    """A pick the robot cannot take: it holds as many objects as it can carry."""
    REFUSED = "refused"
    """The call is not the robot's to run (not one of its skills, not allowed)."""
    BACKEND_ERROR = "backend_error"
    """The robot's backend raised."""
    UNTRUSTED = "untrusted"
    """The answer cannot be trusted (malformed, for another call, two responders)."""
    STOPPED = "stopped"
    """The robot process was shutting down."""


class Outcome(BaseModel):
    """The result of one skill call: status, its kind, a reason on failure, and how long it took
    (``Seconds``: at most a day; a simulated trip that would take longer times out at a day).

    ``kind`` defaults from ``status`` (``succeeded`` or ``failed``) and must agree with it."""

    status: Status
    reason: str | None = None
    duration: Seconds = 0.0
    halted: bool = False
    kind: OutcomeKind = OutcomeKind.FAILED

    @model_validator(mode="before")
    @classmethod
    def _default_kind(cls, data: object) -> object:
        if isinstance(data, dict) and data.get("kind") is None:
            ok = str(data.get("status")) == Status.SUCCEEDED.value
            return {**data, "kind": OutcomeKind.SUCCEEDED if ok else OutcomeKind.FAILED}
        return data

    @model_validator(mode="after")
    def _kind_agrees(self) -> Outcome:
        if (self.kind is OutcomeKind.SUCCEEDED) != (self.status is Status.SUCCEEDED):
            raise ValueError(f"kind {self.kind.value} contradicts status {self.status.value}")
        return self

    @property
    def ok(self) -> bool:
        return self.status is Status.SUCCEEDED

    @classmethod
    def success(cls, duration: float = 0.0) -> Outcome:
        """A call that succeeded after ``duration`` seconds (see ``measured``)."""
        return cls(status=Status.SUCCEEDED, duration=measured(duration), kind=OutcomeKind.SUCCEEDED)

    @classmethod
    def failure(cls, reason: str, duration: float = 0.0, halted: bool = False,
                kind: OutcomeKind = OutcomeKind.FAILED) -> Outcome:
        """A call that failed after ``duration`` seconds (see ``measured``)."""
        return cls(status=Status.FAILED, reason=reason, duration=measured(duration), halted=halted,
                   kind=kind)

    def feedback(self) -> str:
        """The user turn of the paper's dialogue: ``succeeded`` or ``failed (reason)``."""
        return "succeeded" if self.ok else f"failed ({self.reason})"


def measured(duration: float) -> float:
    """A call's duration as an outcome holds it: past ``MAX_DURATION`` (a call waited on for
    the longest timeout, a day, and the moment it took to cancel), a day; a negative, infinite
    or NaN one stays, for the outcome to refuse (a backend's bug)."""
    return MAX_DURATION if MAX_DURATION < duration < math.inf else duration
