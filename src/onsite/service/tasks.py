"""A task of the household service as a value: its state, its plan, its steps, its result."""

from __future__ import annotations

from enum import StrEnum

from pydantic import BaseModel, ConfigDict, Field, field_validator

from onsite.execution.trace import Step
from onsite.limits import MAX_INSTRUCTION_CHARS
from onsite.planning import Assignment, Decomposition
from onsite.runs import ObjectFate, RunResult, RunStatus

MIN_PRIORITY, MAX_PRIORITY = -100, 100


class TaskState(StrEnum):
    """Where a task is: waiting, being planned, on the robots, or ended (how)."""

    QUEUED = "queued"
    PLANNING = "planning"
    RUNNING = "running"
    SUCCEEDED = "succeeded"
    PARTLY = "partly"
    FAILED = "failed"
    CANCELLED = "cancelled"
    REFUSED = "refused"

    @property
    def ended(self) -> bool:
        return self not in (TaskState.QUEUED, TaskState.PLANNING, TaskState.RUNNING)


ENDED = [s for s in TaskState if s.ended]


def ended_as(status: RunStatus) -> TaskState:
    """A finished run's task state (an interrupted run was cancelled)."""
    return {RunStatus.SUCCEEDED: TaskState.SUCCEEDED, RunStatus.PARTLY: TaskState.PARTLY,
            RunStatus.FAILED: TaskState.FAILED, RunStatus.INTERRUPTED: TaskState.CANCELLED,
            RunStatus.REFUSED: TaskState.REFUSED}[status]


class TaskRequest(BaseModel):
    """What a client submits: the instruction, and optionally a planner and a priority (higher
    runs first among tasks waiting for the same robots)."""

    model_config = ConfigDict(extra="forbid", strict=True)

    instruction: str = Field(min_length=1, max_length=MAX_INSTRUCTION_CHARS)
    planner: str | None = Field(default=None, min_length=1, max_length=64)
    priority: int = Field(default=0, ge=MIN_PRIORITY, le=MAX_PRIORITY)

    @field_validator("instruction")
    @classmethod
    def _text(cls, value: str) -> str:
        if not value.strip():  # text that is not UTF-8 (a lone surrogate) is refused when parsed
            raise ValueError("the instruction is empty: say what the robots should do")
        return value


class TaskPlan(BaseModel):
    """A task's plan: the decomposition and who does what, with each assignment's reason."""

    decomposition: Decomposition
    allocation: dict[str, Assignment]


class TaskStep(BaseModel):
    """One finished skill call of a task's robot."""

    robot: str
    step: Step


class TaskSummary(BaseModel):
    """A task in a list: its state and timings (epoch seconds), no plan, steps or result."""

    id: int
    instruction: str
    planner: str
    priority: int = 0
    state: TaskState
    reason: str = ""
    robots: list[str] = Field(default_factory=list)
    submitted: float
    planned: float | None = None
    started: float | None = None
    finished: float | None = None


class Task(TaskSummary):
    """One task as the service keeps it (``GET /v1/tasks/ID``): with its plan (the decomposition,
    the allocation with reasons), every step, every object's fate and the run's result."""

    plan: TaskPlan | None = None
    steps: list[TaskStep] = Field(default_factory=list)
    fates: list[ObjectFate] = Field(default_factory=list)
    result: RunResult | None = None

    def summary(self) -> TaskSummary:
        return TaskSummary.model_validate(self.model_dump(include=set(TaskSummary.model_fields)))
