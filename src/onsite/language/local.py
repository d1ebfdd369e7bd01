"""The local backend: any GGUF file (the embedded SmolLM2 by default) run in process by llama.cpp."""

from __future__ import annotations

import os
import threading
from collections.abc import Callable
from pathlib import Path
from typing import Any

from onsite.core.documents import JsonObject
from onsite.errors import UsageError
from onsite.language.base import ChatModel
from onsite.language.embedded import EMBEDDED_FILE, embedded_path
from onsite.language.entries import Scored
from onsite.language.errors import ModelError, ModelTimeout
from onsite.language.fingerprint import check_gguf, file_digest
from onsite.language.llama_runtime import chat_formatter, load_llama, stop_when
from onsite.language.llama_scoring import score_continuations
from onsite.language.response_cache import ResponseCache
from onsite.language.sentences import Embedder, embedded_embedder
from onsite.language.types import Message, Reply, Request

# Continuations scored in one decode at most (each in a sequence of its own).
SCORING_SEQUENCES = 128
# How scoring prompts are rendered (in cache keys: a change makes cached scores stale).
SCORING_FORMAT = 2


def scoring_text(render: Callable[[list[Message]], str], prompt: list[Message]) -> str:
    """The text continuations are scored after: a final assistant message is the start of the
    model's own answer, so it continues that turn instead of being closed and followed by a
    new one."""
    if prompt and prompt[-1]["role"] == "assistant":
        return render(prompt[:-1]) + prompt[-1]["content"]
    return render(prompt)


class LocalModel(ChatModel):
    """A GGUF model in process: greedy at temperature 0 (deterministic), grammar-constrained
    JSON for a ``schema``, and scoring with the prompt evaluated once for all continuations
    (decoded together, each in a sequence of its own).

    ``n_threads`` (for generation and prompt batches) defaults to half the CPUs (about the
    physical cores): llama.cpp's threads spin-wait on each other, so using every CPU stalls
    badly when anything else runs. A call stops generating at its deadline (``timeout``,
    two minutes by default) and raises ModelTimeout.
    """

    default_timeout = 120.0

    def __init__(
        self,
        path: Path | None = None,
        *,
        n_ctx: int = 4096,
        n_threads: int | None = None,
        extra_buffers: bool = False,
        reuse_prefix: bool = True,
        parallel_scoring: bool = True,
        cache: bool | ResponseCache = True,
        transcript: Path | None = None,
        timeout: float | None = None,
    ) -> None:
        super().__init__(f"local:{path.name if path else EMBEDDED_FILE}", cache=cache,
                         transcript=transcript, timeout=timeout)
        self.path = path
        self.n_ctx = n_ctx
        self.n_threads = n_threads or max(1, (os.cpu_count() or 2) // 2)
        self.extra_buffers = extra_buffers
        self.reuse_prefix = reuse_prefix
        self.parallel_scoring = parallel_scoring
        self._llm: Any = None
        self._format: Callable[[list[Message]], str] | None = None
        self._lock = threading.Lock()

    def sentence_embedder(self) -> Embedder | None:
        """For the embedded model, the shipped sentence embedder (the ``embed`` extra; None,
        said once, without it); none for another GGUF file (its settings were never chosen)."""
        return embedded_embedder() if self.path is None else None

    def weights(self) -> Path:
        """The GGUF file this model runs (the embedded one when no path was given)."""
        path = self.path if self.path is not None else embedded_path()
        if not path.is_file():
            raise UsageError(f"no GGUF file at {path}; give local:PATH.gguf an existing file",
                             param="model")
        return path

    def cache_identity(self) -> str:
        """The name plus the sha256 of the weights, so only the same file shares answers."""
        folder = self._cache.folder if self._cache is not None else None
        digest = file_digest(self.weights(), folder / "gguf" if folder is not None else None)
        return f"{self.name}|sha256:{digest}|scoring:{SCORING_FORMAT}"

    def count_tokens(self, messages: list[Message]) -> int:
        """How many tokens ``messages`` take once formatted with the model's chat template."""
        self.setup()
        assert self._format is not None
        with self._lock:
            return len(self._tokens(self._format(messages), special=True))

    def reset(self) -> None:
        """Forget the evaluated tokens, so the next call evaluates its prompt from scratch."""
        with self._lock:
            if self._llm is not None:
                self._llm.reset()

    def _setup(self) -> None:
        """Load the weights (fast for small models) and the model's chat template."""
        path = self.weights()
        check_gguf(path)
        try:
            self._llm = load_llama(path, n_ctx=self.n_ctx, seed=0, n_threads=self.n_threads,
                                   extra_buffers=self.extra_buffers,
                                   sequences=SCORING_SEQUENCES)
            self._format = chat_formatter(self._llm)
            stop_when(self._llm, self._clock.passed)
        except Exception as err:  # llama.cpp and the template loader raise many kinds
            if self._llm is not None:
                self._llm.close()
            self._llm = None
            if isinstance(err, UsageError):  # llama-cpp-python is missing: it says so
                raise
            raise UsageError(f"cannot load {path.name} as a GGUF model ({_first_line(err)});"
                             " check the file, or give local:PATH.gguf another one",
                             param="model") from None

    def _close(self) -> None:
        """Free the weights."""
        with self._lock:
            if self._llm is not None:
                self._llm.close()
            self._llm = None

    def _complete(self, request: Request) -> Reply:
        """Generate with llama.cpp; a schema becomes a grammar so the output parses."""
        options: JsonObject = {"max_tokens": request.max_tokens,
                                   "temperature": request.temperature, "seed": request.seed}
        if request.schema is not None:
            options["response_format"] = {"type": "json_object", "schema": request.schema}
        with self._lock:
            try:
                response = self._llm.create_chat_completion(request.messages, **options)
            except ValueError as err:
                raise ModelError(f"{self.name}: {err}; shorten the prompt") from None
        self._check_deadline()
        usage = response.get("usage") or {}
        return Reply(response["choices"][0]["message"]["content"] or "",
                     int(usage.get("prompt_tokens", 0)), int(usage.get("completion_tokens", 0)))

    def _score(self, prompt: list[Message], continuations: list[str]) -> Scored:
        """Score continuations after the chat-formatted prompt, sharing the evaluated prompt."""
        assert self._format is not None
        with self._lock:
            prefix = self._tokens(scoring_text(self._format, prompt), special=True)
            options = [self._tokens(text, special=False) for text in continuations]
            longest = len(prefix) + max(len(tokens) for tokens in options)
            if longest > self.n_ctx:
                raise ModelError(f"{self.name}: prompt and continuation need {longest} tokens,"
                                 f" more than the context window of {self.n_ctx}; shorten them")
            scores, evaluated = score_continuations(self._llm, prefix, options,
                                                    reuse=self.reuse_prefix,
                                                    parallel=self.parallel_scoring,
                                                    check=self._check_deadline)
        return Scored(scores, evaluated)

    def _check_deadline(self) -> None:
        """ModelTimeout if the call's deadline has passed."""
        if self._clock.passed():
            raise ModelTimeout(f"{self.name}: no answer within {self.timeout:g} s; allow a"
                               " longer timeout or use a smaller model")

    def _tokens(self, text: str, *, special: bool) -> list[int]:
        """Token ids of ``text``; the chat prompt gets the model's BOS if it uses one."""
        return list(self._llm.tokenize(text.encode("utf-8"), add_bos=special, special=special))


def _first_line(err: Exception) -> str:
    """An exception's message, cut to its first line and without a trailing file path."""
    lines = str(err).strip().splitlines()
    text = lines[0].split(": /")[0] if lines else type(err).__name__
    return text[:200]
