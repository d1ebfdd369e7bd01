"""Planner events are typed values: one union told apart by ``event``, failure kinds as enums,
the same JSON shape in ``onsite run --json`` and back."""

from __future__ import annotations

import json
from typing import Any, get_args

import pytest
from pydantic import TypeAdapter

from onsite.knowledge_sets import paper_tables
from onsite.language import (
    EmptyChoice,
    ModelError,
    ModelResponseError,
    ModelTimeout,
    ModelUnavailable,
    ScoringUnsupported,
    ScriptedModel,
)
from onsite.pipeline import RunResult, run_simulated
from onsite.planning.events import (
    Calibrating,
    FailureKind,
    Fallback,
    GroundedFallback,
    GroundedStep,
    Invalid,
    LexiconFallback,
    MakespanOverride,
    NoKnownObjects,
    Note,
    Override,
    PlannerEvent,
    RandomFallback,
    Ranked,
    Repaired,
    ScoringFailed,
    UnknownObject,
    WeakEvidence,
)
from onsite.planning.llm_io import ask_validated, failure_of
from onsite.planning.planners.registry import make_planner
from onsite.scenario import load_scenario

ASK = [{"role": "user", "content": "yes or no?"}]
SCHEMA = {"type": "object"}
EVENT: TypeAdapter[PlannerEvent] = TypeAdapter(PlannerEvent)
EVERY_KIND: list[PlannerEvent] = [
    Invalid(stage="decompose", failure=FailureKind.NOT_JSON, problem="not JSON", reply="{"),
    Repaired(stage="decompose"),
    Fallback(stage="plan", failure=FailureKind.TIMEOUT, problem="ModelTimeout: late"),
    ScoringFailed(stage="allocate", problem="ScoringUnsupported: chat only"),
    GroundedFallback(),
    RandomFallback(),
    LexiconFallback(),
    GroundedStep(robot="robot1", call="navigation(kitchen)"),
    Override(subtask="s1", object="apple", proposed="robot2", chosen="robot1",
             scores={"robot1": 0.9, "robot2": 0.1}),
    MakespanOverride(proposed=120.5, optimal=60.25),
    NoKnownObjects(),
    UnknownObject(note="no robot knows a laptop"),
    Calibrating(forms=["apple", "apples"], note="calibrating 2 forms"),
    Ranked(top=[("toothbrush", -1.5), ("toothpaste", -2.25)]),
    WeakEvidence(best="plate"),
    Note(stage="plan", note="a planner of the user's own says why"),
]
"""One event of each kind, with every field set away from its default where it has one."""


class Failing:
    """A model whose every call fails with ``error`` (counting the calls)."""

    def __init__(self, error: ModelError):
        self.error, self.calls = error, 0

    def complete(self, *args: Any, **kwargs: Any) -> Any:
        self.calls += 1
        raise self.error


def yes_or_no(data: Any) -> tuple[Any, str | None]:
    ok = isinstance(data, dict) and data.get("answer") in ("yes", "no")
    return (data, None) if ok else (None, "say yes or no")


@pytest.mark.parametrize(("error", "kind", "repaired"), [
    (ModelTimeout("no answer within 30 s"), FailureKind.TIMEOUT, False),
    (ModelUnavailable("cannot reach the server"), FailureKind.UNAVAILABLE, False),
    (EmptyChoice("nothing to choose"), FailureKind.EMPTY_CHOICE, False),
    (ModelResponseError("not the API's shape"), FailureKind.BAD_RESPONSE, True),
    (ScoringUnsupported("chat only"), FailureKind.MODEL_ERROR, True),
])
def test_a_failure_has_a_kind_that_says_whether_to_repair(error: ModelError, kind: FailureKind,
                                                         repaired: bool) -> None:
    assert failure_of(error) is kind and kind.repairable is repaired
    model, events = Failing(error), []  # type: ignore[var-annotated]
    assert ask_validated(model, ASK, SCHEMA, yes_or_no, stage="plan", events=events) is None  # type: ignore[arg-type]
    assert model.calls == (2 if repaired else 1)
    assert isinstance(events[-1], Fallback) and events[-1].failure is kind
    assert events[-1].problem == f"{type(error).__name__}: {error}"


@pytest.mark.parametrize(("first", "kind"), [("not json at all", FailureKind.NOT_JSON),
                                             ('{"answer": "maybe"}', FailureKind.INVALID)])
def test_a_wrong_answer_is_repaired_and_says_how_it_was_wrong(first: str, kind: FailureKind) -> None:
    events: list[PlannerEvent] = []
    model = ScriptedModel([first, '{"answer": "yes"}'])
    assert ask_validated(model, ASK, SCHEMA, yes_or_no, stage="decompose", events=events) == {
        "answer": "yes"}
    assert [type(e) for e in events] == [Invalid, Repaired]
    assert isinstance(events[0], Invalid) and events[0].failure is kind and events[0].reply == first


def test_events_keep_their_json_shape_through_a_run() -> None:
    wrong = json.dumps({"assignments": [{"subtask": "s1", "robot": "robot2"},
                                        {"subtask": "s2", "robot": "robot2"}]})
    sc = load_scenario("paper_house")
    run = run_simulated("Could you please find an apple and a banana?", sc, paper_tables(),
                        make_planner("hybrid", model=ScriptedModel([wrong])))
    override = next(e for e in run.events if isinstance(e, Override))
    dumped = json.loads(run.model_dump_json())["events"]
    assert {"stage": "verify", "event": "override", "subtask": "s1", "object": "apple",
            "proposed": "robot2", "chosen": "robot1"}.items() <= next(
        e for e in dumped if e["event"] == "override").items()
    again = RunResult.model_validate_json(run.model_dump_json())
    assert again.events == run.events and override in again.events


def test_a_run_with_events_of_every_kind_round_trips_through_its_json() -> None:
    assert {type(e) for e in EVERY_KIND} == set(get_args(get_args(PlannerEvent)[0]))
    sc = load_scenario("paper_house")
    run = run_simulated("Could you please find an apple and a banana?", sc, paper_tables(),
                        make_planner("grounded")).model_copy(update={"events": EVERY_KIND})
    again = RunResult.model_validate_json(run.model_dump_json())
    assert [type(e) for e in again.events] == [type(e) for e in EVERY_KIND]
    assert again.events == EVERY_KIND and again.model_dump() == run.model_dump()  # all that is saved


def test_an_event_written_before_it_was_typed_still_reads() -> None:
    old = {"stage": "allocate", "event": "grounded fallback", "problem": None}
    assert EVENT.validate_python(old) == GroundedFallback()
    untyped = EVENT.validate_python({"stage": "plan", "event": "fallback", "problem": "x",
                                     "reply": ""})
    assert isinstance(untyped, Fallback) and untyped.failure is FailureKind.MODEL_ERROR
    fallback = EVENT.validate_python({"stage": "plan", "event": "fallback", "failure": "timeout",
                                      "problem": "ModelTimeout: late", "reply": ""})
    assert isinstance(fallback, Fallback) and not fallback.failure.repairable


def test_an_unknown_event_kind_is_refused() -> None:
    with pytest.raises(ValueError, match="does not match any of the expected tags"):
        EVENT.validate_python({"stage": "plan", "event": "teleported"})
