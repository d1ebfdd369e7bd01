"""The trace of a run: every robot's steps, like the paper's Robot 2 action-sequence table."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Literal

from pydantic import BaseModel, ConfigDict, Field

from onsite.core.numbers import RunSeconds, StepNumber
from onsite.core.skills import Skill, Status

ClockKind = Literal["simulated", "wall"]


class Step(BaseModel):
    """One executed skill call with its outcome and its times (simulated or wall seconds)."""

    step: StepNumber
    skill: Skill
    argument: str
    outcome: Status
    reason: str | None = None
    start: RunSeconds
    end: RunSeconds
    placed: list[str] = Field(default_factory=list, exclude_if=lambda v: not v)


class StepStart(BaseModel):
    """A skill call a robot has just begun: its step number, skill, argument (the target) and
    start time (run seconds, as its ``Step`` will say)."""

    step: StepNumber
    skill: Skill
    argument: str
    start: RunSeconds


class Reallocation(BaseModel):
    """A subtask moved from one robot to another during the run."""

    model_config = ConfigDict(populate_by_name=True, serialize_by_alias=True)

    subtask: str
    object: str
    from_robot: str = Field(alias="from", serialization_alias="from")
    to: str
    time: RunSeconds
    reason: str = ""


class RobotTrace(BaseModel):
    """What one robot did."""

    steps: list[Step] = Field(default_factory=list)
    halted: bool = False
    halt_reason: str | None = None

    @property
    def busy(self) -> float:
        """Total time spent executing skills."""
        return sum(s.end - s.start for s in self.steps)

    @property
    def end(self) -> float:
        return self.steps[-1].end if self.steps else 0.0


def held_after(steps: Sequence[Step]) -> list[str]:
    """What a robot holds after ``steps``: a successful pick adds its object, a successful place
    puts down what it lists (the first picked, when a step lists nothing)."""
    held: list[str] = []
    for s in steps:
        if s.outcome is not Status.SUCCEEDED:
            continue
        if s.skill is Skill.PICK:
            held.append(s.argument)
        elif s.skill is Skill.PLACE:
            for obj in s.placed or held[:1]:
                if obj in held:
                    held.remove(obj)
    return held


def loads(trace: RobotTrace) -> list[tuple[float, list[str]]]:
    """Every change of what the robot holds: (time, objects held from then on), from 0 s."""
    out: list[tuple[float, list[str]]] = [(0.0, [])]
    for i, s in enumerate(trace.steps):
        if s.outcome is Status.SUCCEEDED and s.skill in (Skill.PICK, Skill.PLACE):
            out.append((s.end, held_after(trace.steps[: i + 1])))
    return out


class Trace(BaseModel):
    """All robots' steps, keyed by robot id, and the subtasks that moved between them."""

    robots: dict[str, RobotTrace]
    reallocations: list[Reallocation] = Field(default_factory=list)
    clock: ClockKind = "simulated"
    started_at: float | None = None
    """When the run began in epoch seconds (a wall-clock run; None for simulated time)."""

    @property
    def makespan(self) -> float:
        return max((t.end for t in self.robots.values()), default=0.0)
