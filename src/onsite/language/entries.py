"""What backends return and how it is stored in the response cache (and read back)."""

from __future__ import annotations

from dataclasses import dataclass

from onsite.core.documents import JsonObject
from onsite.core.numbers import MAX_LOGPROB
from onsite.language.types import Reply


@dataclass(frozen=True)
class Scored:
    """What a scoring backend returns: one log-probability per continuation, tokens evaluated."""

    logprobs: list[float]
    tokens: int = 0


def reply_from_entry(entry: JsonObject) -> Reply | None:
    """A cached completion, or None if the entry is not one."""
    text = entry.get("text")
    tokens = _counts(entry, "prompt_tokens", "completion_tokens")
    if not isinstance(text, str) or tokens is None:
        return None
    return Reply(text, *tokens)


def scored_from_entry(entry: JsonObject) -> Scored | None:
    """Cached scores, or None if the entry is not one (or holds a score that is not a finite
    number within ``MAX_LOGPROB``: asked again)."""
    scores = entry.get("scores")
    if not isinstance(scores, list) or not all(
            isinstance(s, int | float) and -MAX_LOGPROB <= s <= MAX_LOGPROB for s in scores):
        return None
    tokens = _counts(entry, "tokens")
    return None if tokens is None else Scored([float(s) for s in scores], tokens[0])


def _counts(entry: JsonObject, *keys: str) -> list[int] | None:
    """The entry's token counts (0 when absent), or None if one is not a whole number."""
    values = [entry.get(key, 0) for key in keys]
    ok = all(isinstance(v, int) and not isinstance(v, bool) and v >= 0 for v in values)
    return values if ok else None
