"""A run as a value: what to do and how (``RunSpec``), checked once, the same for every robot
provider (simulated robots, your own backends, a fleet)."""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated, Any

from pydantic import BaseModel, ConfigDict, Field, SkipValidation, ValidationError

from onsite.core.skills import SkillCall
from onsite.errors import UsageError, first_problem
from onsite.limits import Seed
from onsite.planning import Allocation, Decomposition, PlannerProtocol
from onsite.sim.faults import Fault

MAX_SECONDS = 1e7
"""About four months: longer than any skill, short of every time type's bound."""

_FROZEN = ConfigDict(frozen=True, strict=True, extra="forbid", arbitrary_types_allowed=True)


class GivenPlan(BaseModel):
    """A plan made before the run (a journaled run being resumed): executed as it is; a robot
    halting still reallocates with the spec's planner."""

    model_config = _FROZEN

    decomposition: Decomposition
    allocation: Allocation


class DeadlinePolicy(BaseModel):
    """How long each skill call may take before its robot counts as halted: ``seconds`` for
    every call, else ``factor`` x the skill's expected duration (as the robot reports it) +
    ``margin``; ``fallback`` seconds for a skill no robot reports a duration of."""

    model_config = _FROZEN

    seconds: float | None = Field(default=None, gt=0, le=MAX_SECONDS)
    factor: float = Field(default=2.0, gt=0, le=1e3)
    margin: float = Field(default=2.0, ge=0, le=MAX_SECONDS)
    fallback: float = Field(default=120.0, gt=0, le=MAX_SECONDS)

    def limit(self, expected: float | None) -> float:
        """The deadline in seconds of a call expected to take ``expected`` seconds (None: unknown)."""
        if self.seconds is not None:
            return self.seconds
        if expected is None or not math.isfinite(expected):
            return self.fallback
        return self.factor * expected + self.margin

    def for_robots(self, expected: dict[str, dict[str, float]]) -> Any:
        """The executor's deadline: a function of robot and call from each robot's expected
        skill durations (a fixed number when ``seconds`` is set)."""
        if self.seconds is not None:
            return self.seconds

        def deadline(robot: str, call: SkillCall) -> float:
            return self.limit(expected.get(robot, {}).get(call.skill.value))

        return deadline


class RunSpec(BaseModel):
    """One run: the instruction, the planner and every setting; checked when made.

    ``adapt`` re-plans while running (None: the planner's choice); a planner whose plans cannot
    adapt refuses ``adapt=True`` here, whichever robots the run is for. ``faults`` are injected
    by simulated robots (another provider refuses them); ``journal`` records the run (a fleet's
    calls, for resuming); ``record_observations`` appends what each robot saw to its log;
    ``given`` is a plan made before (resume); ``deliver_to`` is the place to bring what is found
    to, for robots whose area names none (robots defined by their own knowledge)."""

    model_config = _FROZEN

    instruction: str = Field(max_length=2000)
    planner: Annotated[PlannerProtocol, SkipValidation]
    adapt: bool | None = None
    seed: Seed = 0
    deadline: DeadlinePolicy = DeadlinePolicy()
    knowledge_name: str = ""
    faults: tuple[Fault, ...] = ()
    journal: Path | None = None
    record_observations: Path | None = None
    given: GivenPlan | None = None
    deliver_to: str | None = Field(default=None, min_length=1, max_length=200)

    def model_post_init(self, context: Any) -> None:
        for need in ("decompose", "allocate", "adapts", "execution", "llm_usage"):
            if not callable(getattr(self.planner, need, None)):
                raise UsageError(f"planner {self.planner!r} has no {need}(): give an onsite.Planner",
                                 param="planner")
        if not self.instruction.strip() and self.given is None:
            raise UsageError("the instruction is empty: say what the robots should do",
                             param="instruction")
        self.planner.adapts(self.adapt)  # refuses adapt=True for a planner that cannot adapt

    @property
    def adaptive(self) -> bool:
        """Whether the run re-plans as it goes (as asked, else as the planner prefers)."""
        return self.planner.adapts(self.adapt)


def run_spec(**settings: Any) -> RunSpec:
    """A ``RunSpec``; a setting of the wrong type or out of range is a usage error naming it."""
    try:
        return RunSpec(**settings)
    except ValidationError as err:
        where, what = first_problem(err)
        raise UsageError(f"run setting {where}: {what}", param=where.split(".")[0]) from err
