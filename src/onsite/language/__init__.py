"""Language models for the planners: an embedded local model by default, any OpenAI-compatible
server on request, and a scripted test double; with a response cache and a transcript.

    model = make_model("local")          # or "local:PATH.gguf", "openai:gpt-4o", "scripted"
    reply = model.complete([{"role": "user", "content": "..."}], schema={...})
    scores = model.score(prompt, ["robot1", "robot2"], neutral=neutral_prompt)

Names load from their modules on first use, so listing the backends (``model_forms()``)
imports no backend (no llama.cpp, no OpenAI SDK, no numpy).
"""

from __future__ import annotations

from importlib import import_module
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from onsite.language.base import ChatModel
    from onsite.language.calibration import Calibrator
    from onsite.language.embedded import EMBEDDED_FILE, EmbeddedWeights, find_embedded
    from onsite.language.entries import Scored
    from onsite.language.errors import (
        EmptyChoice,
        ModelError,
        ModelResponseError,
        ModelTimeout,
        ModelUnavailable,
        ScoringUnsupported,
    )
    from onsite.language.local import LocalModel
    from onsite.language.openai_backend import OpenAIModel
    from onsite.language.registry import (
        DEFAULT_SPEC,
        Backend,
        ModelOptions,
        backends,
        known_forms,
        make_model,
        model_forms,
        register,
    )
    from onsite.language.response_cache import ResponseCache
    from onsite.language.schema import parse_json, schema_error
    from onsite.language.scripted import ScriptedModel
    from onsite.language.transcript import Transcript, read_transcript
    from onsite.language.types import Completion, Message, Reply, Request, Usage

_MODULES = {
    "base": ["ChatModel"],
    "calibration": ["Calibrator"],
    "embedded": ["EMBEDDED_FILE", "EmbeddedWeights", "find_embedded"],
    "entries": ["Scored"],
    "errors": ["EmptyChoice", "ModelError", "ModelResponseError", "ModelTimeout",
               "ModelUnavailable", "ScoringUnsupported"],
    "local": ["LocalModel"],
    "openai_backend": ["OpenAIModel"],
    "registry": ["DEFAULT_SPEC", "Backend", "ModelOptions", "backends", "known_forms",
                 "make_model", "model_forms", "register"],
    "response_cache": ["ResponseCache"],
    "schema": ["parse_json", "schema_error"],
    "scripted": ["ScriptedModel"],
    "transcript": ["Transcript", "read_transcript"],
    "types": ["Completion", "Message", "Reply", "Request", "Usage"],
}
_LAZY = {name: f"onsite.language.{module}" for module, names in _MODULES.items() for name in names}
__all__ = [
    "DEFAULT_SPEC",
    "EMBEDDED_FILE",
    "Backend",
    "Calibrator",
    "ChatModel",
    "Completion",
    "EmbeddedWeights",
    "EmptyChoice",
    "LocalModel",
    "Message",
    "ModelError",
    "ModelOptions",
    "ModelResponseError",
    "ModelTimeout",
    "ModelUnavailable",
    "OpenAIModel",
    "Reply",
    "Request",
    "ResponseCache",
    "Scored",
    "ScoringUnsupported",
    "ScriptedModel",
    "Transcript",
    "Usage",
    "backends",
    "find_embedded",
    "known_forms",
    "make_model",
    "model_forms",
    "parse_json",
    "read_transcript",
    "register",
    "schema_error",
]


def __getattr__(name: str) -> Any:
    """Load a name from its module on first use."""
    if name in _LAZY:
        return getattr(import_module(_LAZY[name]), name)
    raise AttributeError(f"module 'onsite.language' has no attribute {name!r}")


def __dir__() -> list[str]:
    return sorted([*globals(), *__all__])
