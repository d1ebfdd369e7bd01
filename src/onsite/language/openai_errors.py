"""Turning the openai SDK's exceptions into onsite's typed errors (never quoting key or URL)."""

from __future__ import annotations

from dataclasses import dataclass

from onsite.errors import UsageError
from onsite.extras import require
from onsite.language.deadline import DeadlinePassed
from onsite.language.errors import (
    ModelError,
    ModelResponseError,
    ModelTimeout,
    ModelUnavailable,
)


@dataclass(frozen=True)
class Failure:
    """What went wrong with one request: a short summary, retryable or not, the error to raise."""

    summary: str
    retryable: bool
    error: Exception
    format_rejected: bool = False


def classify(
    err: Exception, name: str, timeout: float | None, attempts: int, *, asked_format: bool = False
) -> Failure:
    """Classify an exception raised by one request of model ``name``.

    With ``asked_format`` (a ``response_format`` was sent), a 400/422, or any error whose
    message names the response format, counts as the server rejecting that format.
    """
    openai = require("openai", "openai", "an OpenAI-compatible model server")
    if isinstance(err, DeadlinePassed | openai.APITimeoutError):
        within = f"within {timeout:g} s" if timeout is not None else "in time"
        return Failure("timeout", True, ModelTimeout(
            f"{name}: the model server gave no complete answer {within} ({_tries(attempts)});"
            " check the server, or allow a longer timeout"))
    if isinstance(err, openai.APIConnectionError):
        return Failure("connection failed", True, ModelUnavailable(
            f"{name}: cannot reach the model server ({_tries(attempts)}); check that it is"
            " running and that the base URL (or OPENAI_BASE_URL) points at it"))
    if isinstance(err, openai.APIResponseValidationError):
        return Failure("malformed answer", False, not_a_completion(name))
    if isinstance(err, openai.APIStatusError):
        message = _server_message(err)
        failure = _status_failure(err.status_code, message, name, attempts)
        if asked_format and (err.status_code in (400, 422) or "response_format" in message):
            return Failure(failure.summary, False, failure.error, format_rejected=True)
        return failure
    if isinstance(err, ValueError | TypeError | AttributeError | KeyError):
        return Failure("malformed answer", False, not_a_completion(name))
    return Failure(type(err).__name__, False, ModelError(f"{name}: {type(err).__name__}"))


def _status_failure(status: int, message: str, name: str, attempts: int) -> Failure:
    """Classify an HTTP error status."""
    if status == 429 or status >= 500:
        return Failure(f"HTTP {status}", True, ModelUnavailable(
            f"{name}: the server kept answering HTTP {status} ({_tries(attempts)}); wait and"
            " retry, or lower the request rate"))
    if status in (401, 403):
        return Failure(f"HTTP {status}", False, UsageError(
            f"{name}: the server refused the API key (HTTP {status}); check OPENAI_API_KEY"))
    if status == 404:
        return Failure("HTTP 404", False, UsageError(
            f"{name}: the server has no such model or endpoint (HTTP 404); check the model name"
            " and that the base URL ends in /v1"))
    if status in (400, 422):
        return Failure(f"HTTP {status}", False, ModelResponseError(
            f"{name}: the server rejected the request (HTTP {status}): {message}"))
    return Failure(f"HTTP {status}", False, ModelError(f"{name}: HTTP {status}: {message}"))


def _tries(attempts: int) -> str:
    """"1 attempt" or "N attempts"."""
    return f"{attempts} attempt" + ("s" if attempts != 1 else "")


def _server_message(err: Exception) -> str:
    """The server's own error message, shortened."""
    body = getattr(err, "body", None)
    message = body.get("message") if isinstance(body, dict) else None
    text = str(message or getattr(err, "message", "") or "")
    return text[:300]


def not_a_completion(name: str) -> ModelResponseError:
    """The error for an answer that is not a chat completion."""
    return ModelResponseError(
        f"{name}: the server's answer is not an OpenAI chat completion; check that the base"
        " URL points at an OpenAI-compatible /v1 endpoint")
