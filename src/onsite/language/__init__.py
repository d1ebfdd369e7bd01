"""Language models for the planners: an embedded local model by default, any OpenAI-compatible
server on request, and a scripted test double; with a response cache and a transcript.

    model = make_model("local")          # or "local:PATH.gguf", "openai:gpt-4o", "scripted"
    reply = model.complete([{"role": "user", "content": "..."}], schema={...})
    scores = model.score(prompt, ["robot1", "robot2"], neutral=neutral_prompt)
"""

from onsite.language.base import ChatModel
from onsite.language.response_cache import ResponseCache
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
    register,
)
from onsite.language.schema import parse_json, schema_error
from onsite.language.scripted import ScriptedModel
from onsite.language.transcript import Transcript, read_transcript
from onsite.language.types import Completion, Message, Reply, Request, Usage

__all__ = [
    "DEFAULT_SPEC",
    "EMBEDDED_FILE",
    "Backend",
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
    "parse_json",
    "read_transcript",
    "register",
    "schema_error",
]
