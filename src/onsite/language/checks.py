"""Checks of what callers pass to a model: misuse is a ValueError, raised before any call."""

from __future__ import annotations

import re
from collections.abc import Sequence
from typing import Any

from onsite.core.documents import JsonObject
from onsite.core.numbers import MAX_LOGPROB
from onsite.language.entries import Scored
from onsite.language.errors import EmptyChoice, ModelResponseError
from onsite.language.types import ROLES, Message, Request

_SURROGATE = re.compile("[\ud800-\udfff]")
CHOICES = ("enum", "anyOf", "oneOf", "type")
"""Schema keywords whose list is a choice: empty, nothing can match."""


def check_messages(messages: list[Message]) -> list[Message]:
    """The messages as plain dicts; ValueError if they are not chat messages."""
    if not isinstance(messages, list) or not messages:
        raise ValueError("messages must be a non-empty list of {'role', 'content'} dicts")
    for message in messages:
        if not isinstance(message, dict) or not isinstance(message.get("content"), str):
            raise ValueError(f"a message must be a dict with a 'content' string, not {message!r}")
        if message.get("role") not in ROLES:
            raise ValueError(f"a message role must be one of {ROLES}, not {message.get('role')!r}")
    return [{"role": m["role"], "content": clean_text(m["content"])} for m in messages]


def clean_text(text: str) -> str:
    """``text`` as valid Unicode: lone surrogates (undecodable bytes from a command line or a
    file read with ``surrogateescape``) become U+FFFD, so no encoder downstream fails."""
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        return _SURROGATE.sub("\ufffd", text)
    return text


def check_scores(model: str, scored: Scored) -> Scored:
    """``scored`` unchanged when every log-probability is a finite number within
    ``MAX_LOGPROB``; else a ``ModelResponseError`` naming the first that is not (the planners
    go on without the scores, as after any unusable answer)."""
    for value in scored.logprobs:
        if not (isinstance(value, int | float) and -MAX_LOGPROB <= value <= MAX_LOGPROB):  # NaN too
            raise ModelResponseError(f"{model}: a score of {value!r} is not a log-probability "
                                     f"(a finite number within {MAX_LOGPROB:g})")
    return scored


def check_continuations(continuations: Sequence[str]) -> list[str]:
    """The continuations as a list (maybe empty); ValueError unless they are non-empty strings."""
    options = list(continuations)
    if not all(isinstance(c, str) and c for c in options):
        raise ValueError("continuations must be a list of non-empty strings")
    return [clean_text(c) for c in options]


def check_params(request: Request) -> None:
    """ValueError on sampling parameters no backend accepts."""
    if request.max_tokens < 1:
        raise ValueError(f"max_tokens must be at least 1, not {request.max_tokens}")
    if not 0.0 <= request.temperature <= 2.0:
        raise ValueError(f"temperature must be within 0..2, not {request.temperature}")
    if request.schema is not None and not isinstance(request.schema, dict):
        raise ValueError("schema must be a JSON-schema dict")
    if request.schema is not None:
        check_schema(request.schema)


def check_schema(schema: JsonObject) -> None:
    """EmptyChoice if the schema offers an empty choice anywhere (``enum``, ``anyOf``,
    ``oneOf`` or ``type`` as ``[]``): no reply could match it, and the llama.cpp grammar
    built from it is invalid (it crashes the process)."""
    where = _empty_choice(schema, "schema")
    if where is not None:
        raise EmptyChoice(f"{where} is an empty list, so no reply can match; check for an empty"
                          " choice (no objects, robots or places) before asking the model")


def _empty_choice(node: Any, where: str) -> str | None:
    """The path of the first empty choice list in a schema, or None."""
    if isinstance(node, dict):
        for key in CHOICES:
            if isinstance(node.get(key), list) and not node[key]:
                return f"{where}.{key}"
        items = list(node.items())
    elif isinstance(node, list):
        items = [(str(i), v) for i, v in enumerate(node)]
    else:
        return None
    for key, value in items:
        found = _empty_choice(value, f"{where}.{key}")
        if found is not None:
            return found
    return None
