"""What a planner did that a user should see: one typed event per kind, told apart by ``event``.

Events are values: a stage appends them as it decides (a repair, a fallback, an override), the
run's result carries them (``RunResult.events``, ``onsite run --json``) and the viewers read
them. ``FailureKind`` says why a model's answer could not be used, and whether asking the model
again with what was wrong (a repair) can help.
"""

from __future__ import annotations

from enum import StrEnum
from typing import Annotated, Literal

from pydantic import BaseModel, Field

from onsite.core.numbers import ExpectedSeconds, Score

Stage = Literal["decompose", "allocate", "verify", "plan"]


class FailureKind(StrEnum):
    """Why a model's answer was not used."""

    TIMEOUT = "timeout"
    UNAVAILABLE = "unavailable"
    EMPTY_CHOICE = "empty choice"
    BAD_RESPONSE = "bad response"
    MODEL_ERROR = "model error"
    NOT_JSON = "not json"
    INVALID = "invalid"

    @property
    def repairable(self) -> bool:
        """Whether a repair can help: not for a server that is down or late, nor an empty choice
        (asking again would only wait for another deadline)."""
        return self not in (FailureKind.TIMEOUT, FailureKind.UNAVAILABLE, FailureKind.EMPTY_CHOICE)


class _Event(BaseModel):
    stage: Stage


class Invalid(_Event):
    """The model's answer was wrong; it is asked once more, told what was wrong."""

    event: Literal["invalid"] = "invalid"
    failure: FailureKind = FailureKind.INVALID
    problem: str
    reply: str = ""


class Repaired(_Event):
    """The second answer, after a repair, was right."""

    event: Literal["repaired"] = "repaired"


class Fallback(_Event):
    """No usable answer: the stage goes on without the model (see the next fallback event)."""

    event: Literal["fallback"] = "fallback"
    failure: FailureKind = FailureKind.MODEL_ERROR  # runs recorded before kinds read as this
    problem: str
    reply: str = ""


class ScoringFailed(_Event):
    """Scoring (closed-set likelihoods) failed; the stage goes on without it."""

    event: Literal["scoring failed"] = "scoring failed"
    failure: FailureKind = FailureKind.MODEL_ERROR
    problem: str


class GroundedFallback(_Event):
    """The allocation is the grounded one, the model's having failed."""

    stage: Stage = "allocate"
    event: Literal["grounded fallback"] = "grounded fallback"


class RandomFallback(_Event):
    """The allocation is random, the model's having failed."""

    stage: Stage = "allocate"
    event: Literal["random fallback"] = "random fallback"


class LexiconFallback(_Event):
    """The decomposition is the lexicon's, the model's having failed."""

    stage: Stage = "decompose"
    event: Literal["lexicon fallback"] = "lexicon fallback"


class GroundedStep(_Event):
    """A robot took the grounded policy's step, the model's proposal having failed."""

    stage: Stage = "plan"
    event: Literal["grounded step"] = "grounded step"
    robot: str
    call: str


class Override(_Event):
    """The robots' knowledge clearly contradicted the model's choice of robot."""

    stage: Stage = "verify"
    event: Literal["override"] = "override"
    subtask: str
    object: str
    proposed: str
    chosen: str
    scores: dict[str, Score] = Field(default_factory=dict)


class MakespanOverride(_Event):
    """The proposed allocation's expected makespan was far over the optimum: replaced."""

    stage: Stage = "verify"
    event: Literal["override: makespan"] = "override: makespan"
    proposed: ExpectedSeconds
    optimal: ExpectedSeconds


class NoKnownObjects(_Event):
    """No robot knows any object, so nothing can be decomposed or inferred."""

    stage: Stage = "decompose"
    event: Literal["no known objects"] = "no known objects"


class UnknownObject(_Event):
    """The request asks for a particular thing no robot knows."""

    stage: Stage = "decompose"
    event: Literal["unknown object"] = "unknown object"
    note: str


class Calibrating(_Event):
    """Object names new to the model are calibrated (once) before scoring."""

    stage: Stage = "decompose"
    event: Literal["calibrating"] = "calibrating"
    forms: list[str]
    note: str


class Ranked(_Event):
    """The best-scoring labels of an inference, with their scores."""

    stage: Stage = "decompose"
    event: Literal["ranked"] = "ranked"
    top: list[tuple[str, Score]]


class WeakEvidence(_Event):
    """Even the best label scored too weakly: nothing was inferred."""

    stage: Stage = "decompose"
    event: Literal["weak evidence"] = "weak evidence"
    best: str


class Note(_Event):
    """Anything else a planner (a user's own, say) wants the user to see."""

    event: Literal["note"] = "note"
    note: str


PlannerEvent = Annotated[
    Invalid | Repaired | Fallback | ScoringFailed | GroundedFallback | RandomFallback
    | LexiconFallback | GroundedStep | Override | MakespanOverride | NoKnownObjects
    | UnknownObject | Calibrating | Ranked | WeakEvidence | Note,
    Field(discriminator="event"),
]
"""One planner event; ``event`` names its kind."""

Events = list[PlannerEvent]
