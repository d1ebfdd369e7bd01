"""What a run produced: its plan(s) as made, its status, every object's fate, the trace."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from enum import StrEnum
from typing import Annotated

from pydantic import BaseModel, Field

from onsite.core.tasks import Subtask, SubtaskResult
from onsite.execution.trace import ClockKind, Reallocation, RobotTrace
from onsite.limits import RunSeconds, Seed, Timestamp
from onsite.planning import Allocation, Assignment, Decomposition, DecompositionStatus, PlannerEvent


@dataclass(frozen=True)
class Plan:
    """A plan as made: the instruction, its decomposition and the allocation; after a robot
    halted, the reallocated plan (``halted`` names that robot)."""

    instruction: str
    planner: str
    decomposition: Decomposition
    allocation: Allocation
    halted: str = ""


PlanHook = Callable[[Plan], None]
"""Told of the plan before the robots start, and of each reallocation."""


class RunStatus(StrEnum):
    """How a run ended, for callers to act on (the CLI's exit code, a service's task state)."""

    SUCCEEDED = "succeeded"
    """Every object asked for was delivered."""
    PARTLY = "partly"
    """Some were delivered, not all."""
    FAILED = "failed"
    """None was delivered."""
    INTERRUPTED = "interrupted"
    """The run was stopped before its end (its result is partial)."""
    REFUSED = "refused"
    """Nothing to do: the instruction named nothing the robots know."""


class Fate(StrEnum):
    """Where an object asked for ended up."""

    DELIVERED = "delivered"
    HELD = "held"
    """A robot holds it (``holder``): it never reached the gather place."""
    IN_ROOM = "in_room"
    """Never picked (or put back): still where it was."""


class ObjectFate(BaseModel):
    """One object's fate, who holds it (``held``), and from whom that was learnt."""

    object: str
    fate: Fate
    holder: str | None = None
    source: str = "the run's trace"
    detail: str = ""

    def note(self) -> str:
        """The fate in one line for people."""
        what = {Fate.DELIVERED: "delivered", Fate.IN_ROOM: "still in its room",
                Fate.HELD: f"lost in transit (held by {self.holder})"}[self.fate]
        return f"{self.object}: {what}" + (f": {self.detail}" if self.detail else "") + \
            f"; learnt from {self.source}"


class RunResult(BaseModel):
    """Everything one run produced (``onsite run --json`` prints this)."""

    instruction: str
    scenario: str
    planner: str
    knowledge: str
    seed: Seed
    status: DecompositionStatus
    run_status: RunStatus = RunStatus.FAILED
    notes: list[str] = Field(default_factory=list)
    subtasks: list[Subtask]
    allocation: dict[str, Assignment]
    initial_allocation: dict[str, Assignment] = Field(default_factory=dict)
    robots: dict[str, RobotTrace]
    results: list[SubtaskResult]
    reallocations: list[Reallocation] = Field(default_factory=list)
    delivered: list[str]
    undelivered: list[str]
    fates: list[ObjectFate] = Field(default_factory=list)
    """Every object asked for: delivered, held by a robot, or still in its room."""
    halted: list[str]
    success: bool
    makespan: RunSeconds
    clock: ClockKind = "simulated"
    started_at: Timestamp | None = Field(default=None, exclude_if=lambda v: v is None)
    """When a wall-clock run began (epoch seconds, before 2065: a recording's timestamps hold it
    plus a view's span); absent for simulated time and older runs."""
    llm: dict[str, Annotated[int, Field(ge=0, le=10**12, strict=True)]]
    events: list[PlannerEvent] = Field(default_factory=list)

    @property
    def interrupted(self) -> bool:
        return self.run_status is RunStatus.INTERRUPTED

    def holders(self) -> dict[str, str]:
        """Which robot holds which undelivered object."""
        return {f.object: f.holder for f in self.fates if f.fate is Fate.HELD and f.holder}
