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
from typing import Any, TypeVar

from onsite.language import (
    ChatModel,
    EmptyChoice,
    ModelError,
    ModelResponseError,
    ModelTimeout,
    ModelUnavailable,
)
from onsite.language.types import Message

T = TypeVar("T")
Validator = Callable[[Any], tuple[T | None, str | None]]
Events = list[dict[str, Any]]

_JSON = re.compile(r"\{.*\}", re.DOTALL)
_NOT_REPAIRABLE = tuple(f"{kind.__name__}: " for kind in (ModelTimeout, ModelUnavailable,
                                                           EmptyChoice))


def extract_json(text: str) -> Any:
    """The first JSON object in ``text`` (models wrap JSON in prose or code fences)."""
    try:
        return json.loads(text)
    except ValueError:
        match = _JSON.search(text)
        if match is None:
            raise ValueError("no JSON object in the reply") from None
        return json.loads(match.group(0))


def _attempt(model: ChatModel, messages: list[Message], schema: dict[str, Any],
             validate: Validator[T], max_tokens: int) -> tuple[T | None, str, str | None]:
    """One call: (value, raw text, problem). A transport error is a problem too; an answer
    off the schema still goes to ``validate``, which may repair it (an alias for a label)."""
    try:
        text = model.complete(messages, schema=schema, max_tokens=max_tokens).text
    except ModelResponseError as err:
        if not err.text:
            return None, "", f"{type(err).__name__}: {err}"
        text = err.text
    except ModelError as err:
        return None, "", f"{type(err).__name__}: {err}"
    try:
        data = extract_json(text)
    except ValueError as err:
        return None, text, f"not valid JSON ({err})"
    value, problem = validate(data)
    return value, text, problem


def ask_validated(model: ChatModel, messages: list[Message], schema: dict[str, Any],
                  validate: Validator[T], *, stage: str, events: Events,
                  max_tokens: int = 200) -> T | None:
    """Ask for JSON; repair once by telling the model what was wrong; None if still wrong."""
    value, text, problem = _attempt(model, messages, schema, validate, max_tokens)
    if problem is None:
        return value
    if problem.startswith(_NOT_REPAIRABLE):
        events.append({"stage": stage, "event": "fallback", "problem": problem, "reply": ""})
        return None
    events.append({"stage": stage, "event": "invalid", "problem": problem, "reply": text[:300]})
    repair = [*messages, {"role": "assistant", "content": text or "(no answer)"},
              {"role": "user", "content": f"That answer is invalid: {problem}. Answer again "
                                          f"with JSON only."}]
    value, text, problem = _attempt(model, repair, schema, validate, max_tokens)
    if problem is None:
        events.append({"stage": stage, "event": "repaired"})
        return value
    events.append({"stage": stage, "event": "fallback", "problem": problem, "reply": text[:300]})
    return None
