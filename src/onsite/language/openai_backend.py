"""The OpenAI-compatible backend: OpenAI itself, vLLM, Ollama, LM Studio, llama.cpp's server."""

from __future__ import annotations

import hashlib
import json
import logging
import os
import time
from pathlib import Path
from typing import Any

from onsite.core.documents import JsonObject
from onsite.errors import UsageError
from onsite.extras import require
from onsite.language.base import ChatModel
from onsite.language.deadline import DeadlinePassed, run_within
from onsite.language.openai_errors import Failure, classify, not_a_completion
from onsite.language.response_cache import ResponseCache
from onsite.language.types import Message, Reply, Request

log = logging.getLogger(__name__)

FORMATS = ("json_schema", "json_object_schema", "json_object")
"""Ways to ask for JSON, best first; a server that rejects one gets the next."""

LOCAL_KEY = "not-needed"


class OpenAIModel(ChatModel):
    """A chat model behind an OpenAI-compatible HTTP API, with bounded retries (exponential
    backoff on timeouts, connection errors, 429 and 5xx).

    One deadline (``timeout``, 60 s by default) covers a whole call: every attempt, every
    backoff and every byte read, so a server that trickles bytes cannot hold onsite. After a
    server is found down or hung, calls fail at once for ``cooldown`` seconds.
    """

    default_timeout = 60.0

    def __init__(
        self,
        model: str,
        *,
        base_url: str | None = None,
        api_key: str | None = None,
        timeout: float | None = None,
        retries: int = 2,
        backoff: float = 0.5,
        cooldown: float | None = 30.0,
        cache: bool | ResponseCache = True,
        transcript: Path | None = None,
    ) -> None:
        if not model:
            raise UsageError("openai:MODEL needs a model name, e.g. openai:gpt-4o")
        super().__init__(f"openai:{model}", cache=cache, transcript=transcript, timeout=timeout,
                         cooldown=cooldown)
        self.model = model
        self.retries = retries
        self.backoff = backoff
        self._base_url = base_url
        self._api_key = api_key
        self._client: Any = None
        self._format = 0

    def base_url(self) -> str | None:
        """The server's URL: the argument, else ``OPENAI_BASE_URL``, else OpenAI's own."""
        return self._base_url or os.environ.get("OPENAI_BASE_URL") or None

    def cache_identity(self) -> str:
        """The name plus a hash of the server URL, so two servers never share answers."""
        url = (self.base_url() or "").encode("utf-8")
        return f"{self.name}|{hashlib.sha256(url).hexdigest()[:16]}"

    def _setup(self) -> None:
        """Build the SDK client (the SDK's own retries are off: this class retries)."""
        self._client = self._new_client()

    def _new_client(self) -> Any:
        """An SDK client for the server (UsageError without a key or a URL, or the SDK)."""
        openai = require("openai", "openai", "an OpenAI-compatible model server")

        url = self.base_url()
        key = self._api_key or os.environ.get("OPENAI_API_KEY")
        if not key and url is None:
            raise UsageError(f"{self.name} needs OPENAI_API_KEY; set it, or give the base URL of"
                             " a local OpenAI-compatible server", param="base_url")
        _quiet_http_logs()
        return openai.OpenAI(api_key=key or LOCAL_KEY, base_url=url, timeout=self.timeout,
                             max_retries=0)

    def _close(self) -> None:
        """Close the HTTP client."""
        if self._client is not None:
            self._client.close()
        self._client = None

    def _complete(self, request: Request) -> Reply:
        """Send the request, stepping down the JSON formats while the server rejects them."""
        while True:
            try:
                return self._with_retries(request)
            except _FormatRejected as rejected:
                if request.schema is None or self._format + 1 >= len(FORMATS):
                    raise rejected.error from None
                log.info("%s: the server rejected %s output; trying %s", self.name,
                         FORMATS[self._format], FORMATS[self._format + 1])
                self._format += 1

    def _with_retries(self, request: Request) -> Reply:
        """One request, retried with backoff while failures are transient and time is left."""
        attempts = self.retries + 1
        for attempt in range(1, attempts + 1):
            try:
                response = self._send(request)
            except Exception as err:
                failure = classify(err, self.name, self.timeout, attempt,
                                   asked_format=request.schema is not None)
                if failure.format_rejected:
                    raise _FormatRejected(failure) from None
                delay = self.backoff * 2 ** (attempt - 1)
                if not failure.retryable or attempt == attempts or not self._time_for(delay):
                    raise failure.error from None
                log.warning("%s: %s (attempt %d of %d); retrying in %.1f s", self.name,
                            failure.summary, attempt, attempts, delay)
                time.sleep(delay)
            else:
                return _reply_of(response, self.name)
        raise AssertionError("unreachable")

    def _time_for(self, delay: float) -> bool:
        """Whether the deadline leaves time to wait ``delay`` seconds and try again."""
        left = self.time_left()
        return left is None or left > delay + 0.05

    def _send(self, request: Request) -> Any:
        """One HTTP request through the SDK, cut off at the call's deadline."""
        messages, response_format = _with_format(request, FORMATS[self._format])
        options: JsonObject = {"model": self.model, "messages": messages,
                                   "max_tokens": request.max_tokens,
                                   "temperature": request.temperature, "seed": request.seed}
        if response_format is not None:
            options["response_format"] = response_format
        if self._client is None:
            self._client = self._new_client()
        client, left = self._client, self.time_left()
        if left is None:
            return client.chat.completions.create(**options)
        try:
            return run_within(lambda: client.chat.completions.create(**options, timeout=left),
                              left)
        except DeadlinePassed:
            self._client = None  # its connection is stuck: closing it ends the abandoned read
            client.close()
            raise


def _quiet_http_logs() -> None:
    """Keep the HTTP stack's INFO lines (they carry the server URL) out of the user's logs."""
    for name in ("httpx", "httpx2", "httpcore", "httpcore2", "openai"):
        logger = logging.getLogger(name)
        if logger.level == logging.NOTSET:
            logger.setLevel(logging.WARNING)


class _FormatRejected(Exception):
    """The server rejected the request while a JSON format was asked for."""

    def __init__(self, failure: Failure) -> None:
        super().__init__(failure.summary)
        self.error = failure.error


def _with_format(request: Request, form: str) -> tuple[list[Message], JsonObject | None]:
    """The messages and ``response_format`` that ask for JSON in the form ``form``."""
    schema = request.schema
    if schema is None:
        return request.messages, None
    if form == "json_schema":
        return request.messages, {"type": "json_schema",
                                  "json_schema": {"name": "reply", "schema": schema}}
    if form == "json_object_schema":
        return request.messages, {"type": "json_object", "schema": schema}
    hint = {"role": "system", "content": "Reply with only JSON that matches this JSON schema: "
            + json.dumps(schema)}
    return [*request.messages, hint], {"type": "json_object"}


def _reply_of(response: Any, name: str) -> Reply:
    """The text and token counts of a chat completion; ModelResponseError if it is not one."""
    try:
        text = response.choices[0].message.content
    except (AttributeError, IndexError, TypeError, KeyError):
        raise not_a_completion(name) from None
    if not isinstance(text, str):
        raise not_a_completion(name)
    usage = getattr(response, "usage", None)
    prompt = getattr(usage, "prompt_tokens", 0) or 0
    completion = getattr(usage, "completion_tokens", 0) or 0
    return Reply(text, int(prompt), int(completion))
