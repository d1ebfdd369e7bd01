"""The trace of a run: every robot's steps, like the paper's Robot 2 action-sequence table."""

from __future__ import annotations

from pydantic import BaseModel, Field

from onsite.execution.skills import Status


class Step(BaseModel):
    """One executed skill call with its outcome and simulated (or wall) times."""

    step: int
    skill: str
    argument: str
    outcome: Status
    reason: str | None = None
    start: float
    end: float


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


class Trace(BaseModel):
    """All robots' steps, keyed by robot id."""

    robots: dict[str, RobotTrace]
    reallocations: list[dict[str, str]] = Field(default_factory=list)

    @property
    def makespan(self) -> float:
        return max((t.end for t in self.robots.values()), default=0.0)
