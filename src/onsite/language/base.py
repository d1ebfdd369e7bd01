"""The chat-model protocol; the base class owns the loop: cache, transcript, usage, timing."""

from __future__ import annotations

import logging
import threading
import time
from abc import ABC, abstractmethod
from collections.abc import Callable, Sequence
from dataclasses import replace
from pathlib import Path
from types import TracebackType
from typing import ClassVar, Self, TypeVar

from onsite.core.documents import JsonObject
from onsite.language.baseline_tables import Spread
from onsite.language.calibration import Calibrator
from onsite.language.checks import (
    check_continuations,
    check_messages,
    check_params,
    check_scores,
    clean_text,
)
from onsite.language.deadline import CallTimer, check_timeout
from onsite.language.entries import Scored, reply_from_entry, scored_from_entry
from onsite.language.errors import ModelResponseError, ScoringUnsupported
from onsite.language.outage import Outage
from onsite.language.response_cache import ResponseCache, cache_key
from onsite.language.schema import parse_json
from onsite.language.sentences import Embedder
from onsite.language.transcript import Transcript
from onsite.language.types import Completion, Message, Reply, Request, Usage

log = logging.getLogger(__name__)
T = TypeVar("T")


class ChatModel(ABC):
    """A chat model: messages in; text, token counts and latency out; optionally scoring.

    Subclasses implement ``_complete`` (and ``_score`` if they can score); connecting or
    loading weights belongs in ``_setup``, never the constructor. Backend calls are made one
    at a time (a lock: llama.cpp contexts are not thread-safe), each within ``timeout``
    seconds (backends read ``time_left()``); with ``cooldown``, a server found down or hung
    fails the following calls at once for that many seconds. Calibration baselines are kept
    by the model's ``calibrator`` (``Calibrator``).
    """

    default_timeout: ClassVar[float | None] = None
    """The deadline of one call when none is given (None: no deadline)."""

    @property
    def can_score(self) -> bool:
        """Whether ``score`` works here (the subclass implements ``_score``)."""
        return type(self)._score is not ChatModel._score

    def sentence_embedder(self) -> Embedder | None:
        """The sentence embedder that goes with this model's scoring (none by default)."""
        return None

    def __init__(
        self,
        name: str,
        *,
        cache: bool | ResponseCache = False,
        transcript: Path | None = None,
        timeout: float | None = None,
        cooldown: float | None = None,
    ) -> None:
        self.name = name
        self.usage = Usage()
        self.timeout = check_timeout(timeout) if timeout is not None else self.default_timeout
        self._cache = ResponseCache() if cache is True else (cache or None)
        self._transcript = Transcript(transcript) if transcript is not None else None
        self._usage_lock = threading.Lock()
        self._setup_lock = threading.Lock()
        self._call_lock = threading.RLock()
        self._clock = CallTimer()
        self._outage = Outage(cooldown)
        self._ready = False
        self.calibrator = Calibrator(self)

    def __repr__(self) -> str:
        return f"{type(self).__name__}({self.name!r})"

    def setup(self) -> None:
        """Load weights or build the client, once; ``complete`` and ``score`` call it lazily."""
        with self._setup_lock:
            if not self._ready:
                started = time.perf_counter()
                self._setup()
                self._ready = True
                log.info("model %s ready in %.2f s", self.name, time.perf_counter() - started)

    def close(self) -> None:
        """Release weights or connections; a later call sets the model up again."""
        with self._setup_lock:
            if self._ready:
                self._close()
                self._ready = False

    def __enter__(self) -> Self:
        self.setup()
        return self

    def __exit__(
        self, kind: type[BaseException] | None, err: BaseException | None, tb: TracebackType | None
    ) -> None:
        self.close()

    def complete(
        self,
        messages: list[Message],
        *,
        schema: JsonObject | None = None,
        max_tokens: int = 256,
        temperature: float = 0.0,
        seed: int = 0,
    ) -> Completion:
        """Answer ``messages``; with ``schema`` the text is JSON that matches it."""
        request = Request(check_messages(messages), schema, max_tokens, temperature, seed)
        check_params(request)
        started = time.perf_counter()
        key = self._key(lambda: {"kind": "complete", "messages": request.messages,
                                 "schema": schema, "params": request.params()})
        reply = self._lookup(key, reply_from_entry)
        cached = reply is not None
        if reply is None:
            reply = self._guarded(lambda: self._validated(request), _record_of(request))
            self._store(key, {"text": reply.text, "prompt_tokens": reply.prompt_tokens,
                              "completion_tokens": reply.completion_tokens})
        seconds = time.perf_counter() - started
        self._count(reply.prompt_tokens, reply.completion_tokens, seconds, cached)
        self._write({**_record_of(request), "response": reply.text,
                     "prompt_tokens": reply.prompt_tokens,
                     "completion_tokens": reply.completion_tokens,
                     "seconds": round(seconds, 4), "cached": cached})
        return Completion(reply.text, reply.prompt_tokens, reply.completion_tokens, seconds, cached)

    def score(
        self,
        prompt: list[Message],
        continuations: Sequence[str],
        *,
        neutral: list[Message] | None = None,
    ) -> list[float]:
        """Summed token log-probs of each continuation after ``prompt``; PMI given ``neutral``.

        No continuations, no scores: the backend is not asked."""
        prompt = check_messages(prompt)
        neutral = None if neutral is None else check_messages(neutral)
        options = check_continuations(continuations)
        return self._score_counted(prompt, options, neutral, lookup=True)

    def score_spread(self, prompts: list[list[Message]], continuations: Sequence[str]) -> list[Spread]:
        """Each continuation's calibration baseline over ``prompts`` (see ``Calibrator.spreads``)."""
        return self.calibrator.spreads(prompts, continuations)

    def unknown_spreads(self, prompts: list[list[Message]], continuations: Sequence[str]) -> list[str]:
        """The continuations not calibrated over ``prompts`` yet (see ``Calibrator.unknown``)."""
        return self.calibrator.unknown(prompts, continuations)

    def score_fresh(self, prompt: list[Message], continuations: Sequence[str]) -> list[float]:
        """Scores asked of the backend, never of the response cache (a baseline's own rows);
        counted and written down like every call."""
        return self._score_counted(check_messages(prompt), check_continuations(continuations),
                                   None, lookup=False)

    def cache_get(self, payload: JsonObject, decode: Callable[[JsonObject], T | None]
                  ) -> T | None:
        """The response cache's entry for ``payload`` (keyed with this model), decoded."""
        return self._lookup(self._key(lambda: payload), decode)

    def cache_put(self, payload: JsonObject, entry: JsonObject) -> None:
        """Keep ``entry`` in the response cache under ``payload`` (when caching is on)."""
        self._store(self._key(lambda: payload), entry)

    def _score_counted(self, prompt: list[Message], options: list[str],
                       neutral: list[Message] | None, *, lookup: bool) -> list[float]:
        """Score (from the cache when ``lookup`` and known), counted and written down."""
        if not self.can_score:
            raise ScoringUnsupported(
                f"{self.name} cannot score continuations; use a local model (local or"
                " local:PATH.gguf) for scoring"
            )
        if not options:
            return []
        started = time.perf_counter()
        record = {"kind": "score", "messages": prompt, "continuations": options,
                  "neutral": neutral}
        key = self._key(lambda: record) if lookup else None
        scored = self._lookup(key, scored_from_entry)
        cached = scored is not None
        if scored is None:
            scored = self._guarded(lambda: check_scores(self.name, self._scored(prompt, options, neutral)),
                                   record)
            self._store(key, {"scores": scored.logprobs, "tokens": scored.tokens})
        seconds = time.perf_counter() - started
        self._count(scored.tokens, 0, seconds, cached)
        self._write({**record, "scores": scored.logprobs, "prompt_tokens": scored.tokens,
                     "completion_tokens": 0, "seconds": round(seconds, 4), "cached": cached})
        return list(scored.logprobs)

    def cache_identity(self) -> str:
        """What tells this model apart in cache keys (more than ``name`` where names clash)."""
        return self.name

    def time_left(self) -> float | None:
        """Seconds left before the deadline of the backend call in progress (None: no limit)."""
        return self._clock.remaining()

    def _setup(self) -> None:  # noqa: B027  (an optional hook)
        """Load weights or build the client (a hook; the default has nothing to set up)."""

    def _close(self) -> None:  # noqa: B027  (an optional hook)
        """Release what ``_setup`` made (a hook)."""

    @abstractmethod
    def _complete(self, request: Request) -> Reply:
        """The backend's one job: answer ``request`` (the model is set up)."""

    def _score(self, prompt: list[Message], continuations: list[str]) -> Scored:
        """The log-probability of each continuation after ``prompt`` (override to score)."""
        raise ScoringUnsupported(f"{self.name} cannot score continuations")

    def _validated(self, request: Request) -> Reply:
        """Set up, ask the backend, and check a JSON reply against the request's schema."""
        self.setup()
        reply = self._complete(request)
        if not isinstance(reply.text, str):
            raise ModelResponseError(f"{self.name}: the backend's answer is not text")
        reply = replace(reply, text=clean_text(reply.text))
        if request.schema is not None:
            parse_json(reply.text, request.schema)
        return reply

    def _scored(
        self, prompt: list[Message], options: list[str], neutral: list[Message] | None
    ) -> Scored:
        """Set up and score, subtracting the neutral prompt's scores when one is given."""
        self.setup()
        scored = self._score(prompt, options)
        if neutral is None:
            return scored
        base = self._score(neutral, options)
        pmi = [a - b for a, b in zip(scored.logprobs, base.logprobs, strict=True)]
        return Scored(pmi, scored.tokens + base.tokens)

    def _guarded(self, call: Callable[[], T], record: JsonObject) -> T:
        """Run a backend call; on failure count it, write it to the transcript, re-raise."""
        started = time.perf_counter()
        try:
            return self._exclusive(call)
        except Exception as err:
            seconds = time.perf_counter() - started
            with self._usage_lock:
                self.usage.failed_calls += 1
                self.usage.seconds += seconds
            self._write({**record, "error": f"{type(err).__name__}: {err}",
                         "seconds": round(seconds, 4), "cached": False})
            raise

    def _exclusive(self, call: Callable[[], T]) -> T:
        """One backend call at a time, within the deadline, failing fast during an outage."""
        with self._call_lock:
            self._outage.check()
            self.setup()  # loading weights or importing a client is not part of the deadline
            self._clock.start(self.timeout)
            try:
                value = call()
            except Exception as err:
                self._outage.note(err)
                raise
            finally:
                self._clock.stop()
        self._outage.clear()
        return value

    def _key(self, payload: Callable[[], JsonObject]) -> str | None:
        """The cache key of a request to this model (None when caching is off)."""
        if self._cache is None:
            return None
        return cache_key({"model": self.cache_identity(), **payload()})

    def _lookup(self, key: str | None, decode: Callable[[JsonObject], T | None]) -> T | None:
        """A cached answer for ``key`` if caching is on and the entry decodes."""
        if self._cache is None or key is None:
            return None
        entry = self._cache.get(key)
        return None if entry is None else decode(entry)

    def _store(self, key: str | None, entry: JsonObject) -> None:
        """Cache an answer (when caching is on)."""
        if self._cache is not None and key is not None:
            self._cache.put(key, {"model": self.name, **entry})

    def _count(self, prompt_tokens: int, completion_tokens: int, seconds: float, cached: bool) -> None:
        """Add one call to ``usage`` (thread-safe: robots may share a model)."""
        with self._usage_lock:
            self.usage.add(prompt_tokens, completion_tokens, seconds, cached)

    def _write(self, record: JsonObject) -> None:
        """Append to the transcript, when one was asked for."""
        if self._transcript is not None:
            self._transcript.write({"model": self.name, **record})


def _record_of(request: Request) -> JsonObject:
    """The request part of a transcript record."""
    return {"kind": "complete", "messages": request.messages, "schema": request.schema,
            "params": request.params()}
