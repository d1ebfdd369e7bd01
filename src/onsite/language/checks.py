"""Checks of what callers pass to a model: misuse is a ValueError, raised before any call."""

from __future__ import annotations

from collections.abc import Sequence

from onsite.language.types import ROLES, Message, Request


def check_messages(messages: list[Message]) -> list[Message]:
    """The messages as plain dicts; ValueError if they are not chat messages."""
    if not isinstance(messages, list) or not messages:
        raise ValueError("messages must be a non-empty list of {'role', 'content'} dicts")
    for message in messages:
        if not isinstance(message, dict) or not isinstance(message.get("content"), str):
            raise ValueError(f"a message must be a dict with a 'content' string, not {message!r}")
        if message.get("role") not in ROLES:
            raise ValueError(f"a message role must be one of {ROLES}, not {message.get('role')!r}")
    return [{"role": m["role"], "content": m["content"]} for m in messages]


def check_continuations(continuations: Sequence[str]) -> list[str]:
    """The continuations as a list; ValueError unless they are non-empty strings."""
    options = list(continuations)
    if not options or not all(isinstance(c, str) and c for c in options):
        raise ValueError("continuations must be a non-empty list of non-empty strings")
    return options


def check_params(request: Request) -> None:
    """ValueError on sampling parameters no backend accepts."""
    if request.max_tokens < 1:
        raise ValueError(f"max_tokens must be at least 1, not {request.max_tokens}")
    if not 0.0 <= request.temperature <= 2.0:
        raise ValueError(f"temperature must be within 0..2, not {request.temperature}")
    if request.schema is not None and not isinstance(request.schema, dict):
        raise ValueError("schema must be a JSON-schema dict")
