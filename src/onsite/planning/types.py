"""Plain data passed between planning stages: subtasks, decompositions, assignments."""

from __future__ import annotations

from enum import StrEnum

from pydantic import BaseModel, Field

from onsite.core.numbers import ExpectedSeconds, Probability, Score
from onsite.core.tasks import Subtask

__all__ = ["Allocation", "Assignment", "Decomposition", "DecompositionStatus", "Subtask",
           "make_subtasks"]


class DecompositionStatus(StrEnum):
    """Whether the instruction yielded subtasks."""

    OK = "ok"
    NO_KNOWN_OBJECTS = "no_known_objects"


class Decomposition(BaseModel):
    """The subtasks of one instruction, and what could not be resolved to a known object."""

    subtasks: list[Subtask]
    status: DecompositionStatus
    unresolved: list[str] = Field(default_factory=list)
    notes: list[str] = Field(default_factory=list)


class Assignment(BaseModel):
    """Which robot gets a subtask, why, and the numbers behind it (score per robot; the
    expected seconds and the chance of success, where the planner estimates them)."""

    robot: str
    reason: str
    scores: dict[str, Score] = Field(default_factory=dict)
    unknown: bool = False
    expected_cost: ExpectedSeconds | None = None
    success_probability: Probability | None = None


Allocation = dict[str, Assignment]


def make_subtasks(objects: list[str], inferred: bool = False) -> list[Subtask]:
    """One retrieval subtask per object, numbered s1, s2, ..."""
    return [
        Subtask(id=f"s{i}", object=o, description=f"Bring the {o.replace('_', ' ')}.",
                inferred=inferred)
        for i, o in enumerate(objects, start=1)
    ]
