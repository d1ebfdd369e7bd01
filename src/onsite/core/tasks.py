"""Subtasks, their results, and the sequencer protocol the executor drives."""

from __future__ import annotations

from enum import StrEnum
from typing import Protocol

from pydantic import BaseModel, Field

from onsite.core.skills import Outcome, SkillCall


class Subtask(BaseModel):
    """Retrieve one object to the gather room (the paper's functional subtask)."""

    id: str
    object: str
    description: str
    inferred: bool = False
    reason: str | None = None


class SubtaskStatus(StrEnum):
    PENDING = "pending"
    DELIVERED = "delivered"
    FAILED = "failed"


class SubtaskResult(BaseModel):
    """How one subtask ended on one robot."""

    subtask: str
    object: str
    robot: str
    status: SubtaskStatus = SubtaskStatus.PENDING
    reason: str | None = None
    places_tried: list[str] = Field(default_factory=list)


class Sequencer(Protocol):
    """A robot's closed-loop planner: proposes the next skill call and learns its outcome."""

    @property
    def robot(self) -> str: ...

    @property
    def blocking(self) -> bool:
        """Whether ``next_call`` may take a while (a language model, a search): a real-time run
        then asks it off the event loop. A sequencer that answers in microseconds says False."""
        ...

    def add(self, subtask: Subtask) -> None: ...
    def next_call(self) -> SkillCall | None: ...
    def observe(self, call: SkillCall, outcome: Outcome) -> None: ...
    def unfinished(self) -> list[Subtask]: ...
    def drop_unfinished(self) -> list[Subtask]: ...
    def results(self) -> list[SubtaskResult]: ...
