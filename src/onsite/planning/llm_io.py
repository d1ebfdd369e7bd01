"""Asking a language model for JSON it may get wrong: validate, repair once, then give up.

A model's reply is untrusted input. ``ask_validated`` parses it against a schema and a
validator that checks it against the known robots, objects and skills; a reply that fails is
shown back to the model once with what was wrong; a second failure returns None so the caller
falls back to its grounded stage. A server that is down or did not answer in time is not asked
again for a repair (nor is an empty choice), so a stage waits for at most one call's deadline.
Every step is recorded as an event.
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, TypeVar

from onsite.core.documents import JsonObject
from onsite.language import (
    ChatModel,
    EmptyChoice,
    ModelError,
    ModelResponseError,
    ModelTimeout,
    ModelUnavailable,
)
from onsite.language.types import Message
from onsite.planning.events import Events, FailureKind, Fallback, Invalid, Repaired, Stage

T = TypeVar("T")
Validator = Callable[[Any], tuple[T | None, str | None]]

_JSON = re.compile(r"\{.*\}", re.DOTALL)
_KINDS: tuple[tuple[type[ModelError], FailureKind], ...] = (
    (ModelTimeout, FailureKind.TIMEOUT), (ModelUnavailable, FailureKind.UNAVAILABLE),
    (EmptyChoice, FailureKind.EMPTY_CHOICE), (ModelResponseError, FailureKind.BAD_RESPONSE))


@dataclass(frozen=True)
class Problem:
    """Why one answer could not be used: its kind, and what to tell the user (and the model)."""

    kind: FailureKind
    text: str


def failure_of(err: ModelError) -> FailureKind:
    """The kind of a model error (a timeout, a server down, ...)."""
    return next((kind for cls, kind in _KINDS if isinstance(err, cls)), FailureKind.MODEL_ERROR)


def _error(err: ModelError) -> Problem:
    return Problem(failure_of(err), f"{type(err).__name__}: {err}")


def extract_json(text: str) -> Any:
    """The first JSON object in ``text`` (models wrap JSON in prose or code fences)."""
    try:
        return json.loads(text)
    except ValueError:
        match = _JSON.search(text)
        if match is None:
            raise ValueError("no JSON object in the reply") from None
        return json.loads(match.group(0))


def _attempt(model: ChatModel, messages: list[Message], schema: JsonObject,
             validate: Validator[T], max_tokens: int) -> tuple[T | None, str, Problem | None]:
    """One call: (value, raw text, problem). A transport error is a problem too; an answer
    off the schema still goes to ``validate``, which may repair it (an alias for a label)."""
    try:
        text = model.complete(messages, schema=schema, max_tokens=max_tokens).text
    except ModelResponseError as err:
        if not err.text:
            return None, "", _error(err)
        text = err.text
    except ModelError as err:
        return None, "", _error(err)
    try:
        data = extract_json(text)
    except ValueError as err:
        return None, text, Problem(FailureKind.NOT_JSON, f"not valid JSON ({err})")
    value, problem = validate(data)
    return value, text, None if problem is None else Problem(FailureKind.INVALID, problem)


def ask_validated(model: ChatModel, messages: list[Message], schema: JsonObject,
                  validate: Validator[T], *, stage: Stage, events: Events,
                  max_tokens: int = 200) -> T | None:
    """Ask for JSON; repair once by telling the model what was wrong; None if still wrong."""
    value, text, problem = _attempt(model, messages, schema, validate, max_tokens)
    if problem is None:
        return value
    if not problem.kind.repairable:
        events.append(Fallback(stage=stage, failure=problem.kind, problem=problem.text))
        return None
    events.append(Invalid(stage=stage, failure=problem.kind, problem=problem.text,
                          reply=text[:300]))
    repair = [*messages, {"role": "assistant", "content": text or "(no answer)"},
              {"role": "user", "content": f"That answer is invalid: {problem.text}. Answer again "
                                          f"with JSON only."}]
    value, text, problem = _attempt(model, repair, schema, validate, max_tokens)
    if problem is None:
        events.append(Repaired(stage=stage))
        return value
    events.append(Fallback(stage=stage, failure=problem.kind, problem=problem.text,
                           reply=text[:300]))
    return None
