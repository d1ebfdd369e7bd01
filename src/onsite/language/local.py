"""The local backend: any GGUF file (the embedded SmolLM2 by default) run in process by llama.cpp."""

from __future__ import annotations

import os
import threading
from collections.abc import Callable
from pathlib import Path
from typing import Any

from onsite.errors import UsageError
from onsite.language.base import ChatModel, Scored
from onsite.language.cache import ResponseCache
from onsite.language.embedded import EMBEDDED_FILE, embedded_path
from onsite.language.errors import ModelError
from onsite.language.llama_runtime import chat_formatter, load_llama
from onsite.language.llama_scoring import score_continuations
from onsite.language.types import Message, Reply, Request


class LocalModel(ChatModel):
    """A GGUF model in process: greedy at temperature 0 (deterministic), grammar-constrained
    JSON for a ``schema``, and scoring with the prompt evaluated once for all continuations.

    ``n_threads`` (for generation and prompt batches) defaults to half the CPUs (about the
    physical cores): llama.cpp's threads spin-wait on each other, so using every CPU stalls
    badly when anything else runs.
    """

    def __init__(
        self,
        path: Path | None = None,
        *,
        n_ctx: int = 4096,
        n_threads: int | None = None,
        extra_buffers: bool = False,
        reuse_prefix: bool = True,
        cache: bool | ResponseCache = True,
        transcript: Path | None = None,
    ) -> None:
        super().__init__(f"local:{path.name if path else EMBEDDED_FILE}", cache=cache,
                         transcript=transcript)
        self.path = path
        self.n_ctx = n_ctx
        self.n_threads = n_threads or max(1, (os.cpu_count() or 2) // 2)
        self.extra_buffers = extra_buffers
        self.reuse_prefix = reuse_prefix
        self._llm: Any = None
        self._format: Callable[[list[Message]], str] | None = None
        self._lock = threading.Lock()

    def weights(self) -> Path:
        """The GGUF file this model runs (the embedded one when no path was given)."""
        path = self.path if self.path is not None else embedded_path()
        if not path.is_file():
            raise UsageError(f"no GGUF file at {path}; pass --model local:PATH.gguf to an existing"
                             " file")
        return path

    def cache_identity(self) -> str:
        """The name plus the weights' size, so two files with one name do not share answers."""
        return f"{self.name}|{self.weights().stat().st_size}"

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
        self._llm = load_llama(self.weights(), n_ctx=self.n_ctx, seed=0,
                               n_threads=self.n_threads, extra_buffers=self.extra_buffers)
        self._format = chat_formatter(self._llm)

    def _close(self) -> None:
        """Free the weights."""
        with self._lock:
            if self._llm is not None:
                self._llm.close()
            self._llm = None

    def _complete(self, request: Request) -> Reply:
        """Generate with llama.cpp; a schema becomes a grammar so the output parses."""
        options: dict[str, Any] = {"max_tokens": request.max_tokens,
                                   "temperature": request.temperature, "seed": request.seed}
        if request.schema is not None:
            options["response_format"] = {"type": "json_object", "schema": request.schema}
        with self._lock:
            try:
                response = self._llm.create_chat_completion(request.messages, **options)
            except ValueError as err:
                raise ModelError(f"{self.name}: {err}; shorten the prompt") from None
        usage = response.get("usage") or {}
        return Reply(response["choices"][0]["message"]["content"] or "",
                     int(usage.get("prompt_tokens", 0)), int(usage.get("completion_tokens", 0)))

    def _score(self, prompt: list[Message], continuations: list[str]) -> Scored:
        """Score continuations after the chat-formatted prompt, sharing the evaluated prompt."""
        assert self._format is not None
        with self._lock:
            prefix = self._tokens(self._format(prompt), special=True)
            options = [self._tokens(text, special=False) for text in continuations]
            longest = len(prefix) + max(len(tokens) for tokens in options)
            if longest > self.n_ctx:
                raise ModelError(f"{self.name}: prompt and continuation need {longest} tokens,"
                                 f" more than the context window of {self.n_ctx}; shorten them")
            scores, evaluated = score_continuations(self._llm, prefix, options,
                                                    reuse=self.reuse_prefix)
        return Scored(scores, evaluated)

    def _tokens(self, text: str, *, special: bool) -> list[int]:
        """Token ids of ``text``; the chat prompt gets the model's BOS if it uses one."""
        return list(self._llm.tokenize(text.encode("utf-8"), add_bos=special, special=special))
