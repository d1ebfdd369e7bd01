"""Typed errors of the language-model layer, so planners can handle a failing model."""

from __future__ import annotations

from onsite.errors import OnsiteError


class ModelError(OnsiteError):
    """A model call failed at run time (the base of all errors here); the message says what to do."""


class ModelTimeout(ModelError):
    """The model server did not answer within the per-call deadline, even after retries."""


class ModelUnavailable(ModelError):
    """The model could not be reached or kept refusing (connection refused, 429, 5xx)."""


class ModelResponseError(ModelError):
    """The model answered, but the answer is unusable (not the API's shape, or JSON off-schema)."""

    def __init__(self, message: str, text: str | None = None) -> None:
        super().__init__(message)
        self.text = text


class ScoringUnsupported(ModelError):
    """This backend cannot score continuations (e.g. chat-only APIs); use a local model."""


class EmptyChoice(ModelError, ValueError):
    """A schema offers an empty set to choose from (``{"enum": []}``): nothing is asked.

    Also a ValueError (the caller should have noticed that there is nothing to choose).
    """
