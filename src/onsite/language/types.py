"""Plain data of the language-model layer: messages, requests, completions and usage."""

from __future__ import annotations

import json
from dataclasses import asdict, dataclass
from typing import Any

from onsite.core.documents import JsonObject

Message = dict[str, str]
"""One chat message: ``{"role": "system" | "user" | "assistant", "content": "..."}``."""

ROLES = ("system", "user", "assistant")
USAGE_KEYS = ("calls", "cached_calls", "failed_calls", "prompt_tokens", "completion_tokens")
"""The counts a planner reports as ``llm`` (see ``Usage.counts``)."""


@dataclass(frozen=True)
class Request:
    """What one completion call asks for; together with the model it is the cache key."""

    messages: list[Message]
    schema: JsonObject | None = None
    max_tokens: int = 256
    temperature: float = 0.0
    seed: int = 0

    def params(self) -> JsonObject:
        """The sampling parameters, as recorded in the transcript."""
        return {"max_tokens": self.max_tokens, "temperature": self.temperature, "seed": self.seed}


@dataclass(frozen=True)
class Reply:
    """What a backend returns for one request: the text and its token counts."""

    text: str
    prompt_tokens: int = 0
    completion_tokens: int = 0


@dataclass(frozen=True)
class Completion:
    """A model's answer with its cost: token counts, wall seconds, and whether it was cached."""

    text: str
    prompt_tokens: int = 0
    completion_tokens: int = 0
    seconds: float = 0.0
    cached: bool = False

    def parsed(self) -> Any:
        """The text parsed as JSON (for calls made with a ``schema``)."""
        return json.loads(self.text)


@dataclass
class Usage:
    """Cumulative cost of a model: calls (cached ones included), tokens, and wall seconds.

    A cached call counts in ``calls`` and ``cached_calls`` but adds no tokens; ``seconds`` is
    the wall time actually spent inside ``complete``/``score``, so a cached rerun is near zero.
    A ``score`` call counts as one call; the tokens it evaluates count as prompt tokens.
    """

    calls: int = 0
    cached_calls: int = 0
    prompt_tokens: int = 0
    completion_tokens: int = 0
    seconds: float = 0.0
    failed_calls: int = 0

    def add(self, prompt_tokens: int, completion_tokens: int, seconds: float, cached: bool) -> None:
        """Count one call."""
        self.calls += 1
        self.cached_calls += int(cached)
        if not cached:
            self.prompt_tokens += prompt_tokens
            self.completion_tokens += completion_tokens
        self.seconds += seconds

    def counts(self) -> dict[str, int]:
        """What planners report as ``llm``: ``calls`` is every call asked for (answered from
        the cache, by the model, or failed); tokens are those of uncached calls only."""
        return {"calls": self.calls + self.failed_calls, "cached_calls": self.cached_calls,
                "failed_calls": self.failed_calls, "prompt_tokens": self.prompt_tokens,
                "completion_tokens": self.completion_tokens}

    def as_dict(self) -> JsonObject:
        """The usage as plain data for ``--json`` outputs and benchmark records."""
        data = asdict(self)
        data["seconds"] = round(self.seconds, 4)
        return data
