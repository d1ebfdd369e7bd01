"""The built-in backends' factories, imported only when a model of their kind is made."""

from __future__ import annotations

from pathlib import Path

from onsite.errors import UsageError
from onsite.language.base import ChatModel
from onsite.language.local import LocalModel
from onsite.language.openai_backend import OpenAIModel
from onsite.language.registry import ModelOptions
from onsite.language.scripted import ScriptedModel


def make_local(arg: str, options: ModelOptions) -> ChatModel:
    """``local`` (the embedded model) or ``local:PATH.gguf``."""
    if not arg:
        return LocalModel(cache=options.cache, transcript=options.transcript,
                          timeout=options.timeout)
    path = Path(arg).expanduser()
    if path.suffix.lower() != ".gguf":
        raise UsageError(f"{arg!r} is not a .gguf file; local:PATH needs a GGUF model file",
                         param="model")
    if not path.is_file():
        raise UsageError(f"no GGUF file at {arg!r}; check the path in local:PATH.gguf", param="model")
    return LocalModel(path, cache=options.cache, transcript=options.transcript,
                      timeout=options.timeout)


def make_openai(arg: str, options: ModelOptions) -> ChatModel:
    """``openai:MODEL`` on OpenAI, or on the server at ``base_url``/``OPENAI_BASE_URL``."""
    if not arg:
        raise UsageError("openai:MODEL needs a model name, e.g. openai:gpt-4o", param="model")
    return OpenAIModel(arg, base_url=options.base_url, cache=options.cache,
                       transcript=options.transcript, timeout=options.timeout)


def make_scripted(arg: str, options: ModelOptions) -> ChatModel:
    """``scripted`` (no replies) or ``scripted:FILE.json``; never cached, replies go in order."""
    if not arg:
        return ScriptedModel(transcript=options.transcript)
    return ScriptedModel.from_file(Path(arg).expanduser(), transcript=options.transcript)
