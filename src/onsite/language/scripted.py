"""The scripted test double: canned replies and scores, for users' tests of their own planners."""

from __future__ import annotations

import json
from collections.abc import Callable, Sequence
from pathlib import Path

from onsite.errors import UsageError
from onsite.language.base import ChatModel
from onsite.language.entries import Scored
from onsite.language.errors import ModelError
from onsite.language.response_cache import ResponseCache
from onsite.language.sentences import Embedder
from onsite.language.types import Message, Reply, Request

ReplyFn = Callable[[list[Message]], str]
ScoreFn = Callable[[list[Message], list[str]], list[float]]


class ScriptedModel(ChatModel):
    """Answers from a list (in order) or a function of the messages; scores from a function.

    Token counts are word counts, so usage bookkeeping can be tested too. Every request is
    kept in ``requests``. Caching is off unless asked for.
    """

    def __init__(
        self,
        replies: Sequence[str] | ReplyFn = (),
        scores: ScoreFn | None = None,
        *,
        name: str = "scripted",
        cache: bool | ResponseCache = False,
        transcript: Path | None = None,
        embedder: Embedder | None = None,
    ) -> None:
        super().__init__(name, cache=cache, transcript=transcript)
        self._embedder = embedder
        self._reply_fn = replies if callable(replies) else None
        self._replies = [] if callable(replies) else list(replies)
        self._given = len(self._replies)
        self._scores = scores
        self.requests: list[Request] = []

    @classmethod
    def from_file(
        cls, path: Path, *, cache: bool | ResponseCache = False, transcript: Path | None = None
    ) -> ScriptedModel:
        """A scripted model whose replies come from a JSON file: a list of strings, or
        ``{"replies": [...]}``."""
        try:
            data = json.loads(Path(path).read_text(encoding="utf-8"))
        except (OSError, ValueError) as err:
            raise UsageError(f"cannot read scripted replies from {path}: {err}") from None
        replies = data.get("replies") if isinstance(data, dict) else data
        if not isinstance(replies, list) or not all(isinstance(r, str) for r in replies):
            raise UsageError(f"{path} must hold a JSON list of reply strings or"
                             ' {"replies": [...]}')
        return cls(replies, name=f"scripted:{Path(path).name}", cache=cache,
                   transcript=transcript)

    def sentence_embedder(self) -> Embedder | None:
        """The embedder given, if any (none by default: inference as without embeddings)."""
        return self._embedder

    @property
    def can_score(self) -> bool:
        """Whether a score function was given."""
        return self._scores is not None

    @property
    def remaining(self) -> int:
        """How many listed replies are left."""
        return len(self._replies)

    def _complete(self, request: Request) -> Reply:
        """The next canned reply (or the reply function's answer)."""
        self.requests.append(request)
        if self._reply_fn is not None:
            text = self._reply_fn(request.messages)
        elif self._replies:
            text = self._replies.pop(0)
        else:
            raise ModelError(f"{self.name} has no reply left (it was given {self._given});"
                             " script more replies")
        words = sum(len(m["content"].split()) for m in request.messages)
        return Reply(text, words, len(text.split()))

    def _score(self, prompt: list[Message], continuations: list[str]) -> Scored:
        """The score function's values, one per continuation."""
        assert self._scores is not None
        values = [float(v) for v in self._scores(prompt, continuations)]
        if len(values) != len(continuations):
            raise ValueError(f"the score function gave {len(values)} scores for"
                             f" {len(continuations)} continuations")
        return Scored(values, 0)
