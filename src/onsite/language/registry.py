"""Model specs: backends are registered under a kind and made from one spec string."""

from __future__ import annotations

import difflib
import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path

from onsite.errors import UsageError
from onsite.language.base import ChatModel
from onsite.language.deadline import check_timeout
from onsite.language.local import LocalModel
from onsite.language.openai_backend import OpenAIModel
from onsite.language.scripted import ScriptedModel

DEFAULT_SPEC = "local"


@dataclass(frozen=True)
class ModelOptions:
    """The options every backend is made with (from ``--base-url``, ``--no-cache``, ...).

    ``timeout`` is the deadline of one call in seconds (None: the backend's default).
    """

    base_url: str | None = None
    cache: bool = True
    transcript: Path | None = None
    timeout: float | None = None


Factory = Callable[[str, ModelOptions], ChatModel]


@dataclass(frozen=True)
class Backend:
    """A registered backend: its spec kind, the forms of its spec, what it is, its factory."""

    kind: str
    forms: tuple[str, ...]
    summary: str
    factory: Factory


_BACKENDS: dict[str, Backend] = {}


def register(kind: str, factory: Factory, *, forms: tuple[str, ...], summary: str) -> None:
    """Register a backend so ``make_model("KIND:ARG")`` calls ``factory(ARG, options)``."""
    if not kind.isidentifier():
        raise ValueError(f"a backend kind must be an identifier, not {kind!r}")
    _BACKENDS[kind] = Backend(kind, forms, summary, factory)


def backends() -> list[Backend]:
    """The registered backends, in registration order."""
    return list(_BACKENDS.values())


def make_model(
    spec: str | None = None,
    *,
    base_url: str | None = None,
    cache: bool = True,
    transcript: Path | None = None,
    timeout: float | None = None,
) -> ChatModel:
    """The model named by ``spec`` (default ``$ONSITE_MODEL``, else ``local``), not yet set up.

    ``timeout`` bounds each call, in seconds (default: the backend's, 120 s local, 60 s
    servers); a timeout that is not a positive number is a UsageError.
    """
    spec = (spec or os.environ.get("ONSITE_MODEL") or DEFAULT_SPEC).strip()
    try:
        timeout = check_timeout(timeout)
    except ValueError as err:
        raise UsageError(f"{err}; pass --timeout SECONDS, e.g. --timeout 30") from None
    kind, _, arg = spec.partition(":")
    backend = _BACKENDS.get(kind)
    if backend is None:
        raise UsageError(_unknown(spec, kind))
    if base_url and kind != "openai":
        raise UsageError(f"--base-url is for OpenAI-compatible servers; use --model openai:MODEL"
                         f" instead of {spec!r}")
    return backend.factory(arg, ModelOptions(base_url, cache, transcript, timeout))


def known_forms() -> list[str]:
    """Every spec form, for messages and ``onsite models``."""
    return [form for backend in _BACKENDS.values() for form in backend.forms]


def _unknown(spec: str, kind: str) -> str:
    """The message for an unknown spec: the closest kind and all known forms."""
    close = difflib.get_close_matches(kind, list(_BACKENDS), n=1)
    hint = f" (did you mean {close[0]!r}?)" if close else ""
    return f"unknown model {spec!r}{hint}; known forms: {', '.join(known_forms())}"


def _make_local(arg: str, options: ModelOptions) -> ChatModel:
    """``local`` (the embedded model) or ``local:PATH.gguf``."""
    if not arg:
        return LocalModel(cache=options.cache, transcript=options.transcript,
                          timeout=options.timeout)
    path = Path(arg).expanduser()
    if path.suffix.lower() != ".gguf":
        raise UsageError(f"{arg!r} is not a .gguf file; local:PATH needs a GGUF model file")
    if not path.is_file():
        raise UsageError(f"no GGUF file at {arg!r}; check the path in --model local:PATH.gguf")
    return LocalModel(path, cache=options.cache, transcript=options.transcript,
                      timeout=options.timeout)


def _make_openai(arg: str, options: ModelOptions) -> ChatModel:
    """``openai:MODEL`` on OpenAI, or on the server at ``base_url``/``OPENAI_BASE_URL``."""
    if not arg:
        raise UsageError("openai:MODEL needs a model name, e.g. openai:gpt-4o")
    return OpenAIModel(arg, base_url=options.base_url, cache=options.cache,
                       transcript=options.transcript, timeout=options.timeout)


def _make_scripted(arg: str, options: ModelOptions) -> ChatModel:
    """``scripted`` (no replies) or ``scripted:FILE.json``; never cached, replies go in order."""
    if not arg:
        return ScriptedModel(transcript=options.transcript)
    return ScriptedModel.from_file(Path(arg).expanduser(), transcript=options.transcript)


register("local", _make_local, forms=("local", "local:PATH.gguf"),
         summary="a GGUF model run in process by llama.cpp (default: the embedded SmolLM2-135M)")
register("openai", _make_openai, forms=("openai:MODEL",),
         summary="any OpenAI-compatible server: OpenAI (OPENAI_API_KEY), or vLLM, Ollama,"
         " LM Studio, llama.cpp's server via --base-url / OPENAI_BASE_URL")
register("scripted", _make_scripted, forms=("scripted", "scripted:FILE.json"),
         summary="a test double with canned replies (a JSON list of strings)")
