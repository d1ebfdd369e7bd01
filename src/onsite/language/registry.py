"""Model specs: backends are registered under a kind and made from one spec string.

Each kind names a lazy ``module:factory``, so listing the backends (``onsite models``, the
command line's help) imports none of them: no llama.cpp, no OpenAI SDK, no numpy.
"""

from __future__ import annotations

import os
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from onsite.errors import UsageError
from onsite.language.deadline import check_timeout
from onsite.registry import Registry

if TYPE_CHECKING:
    from onsite.language.base import ChatModel

DEFAULT_SPEC = "local"


@dataclass(frozen=True)
class ModelOptions:
    """The options every backend is made with (a base URL, caching, a transcript, a deadline).

    ``timeout`` is the deadline of one call in seconds (None: the backend's default).
    """

    base_url: str | None = None
    cache: bool = True
    transcript: Path | None = None
    timeout: float | None = None


Factory = Callable[[str, ModelOptions], "ChatModel"]


@dataclass(frozen=True)
class Backend:
    """A registered backend: its spec kind, the forms of its spec, what it is, its factory."""

    kind: str
    forms: tuple[str, ...]
    summary: str
    target: str


BACKENDS: Registry[Factory] = Registry("model backend")
_FORMS: dict[str, tuple[str, ...]] = {}
_GIVEN: dict[str, Factory] = {}  # factories registered as objects, not as module:factory


def register(kind: str, factory: str | Factory, *, forms: tuple[str, ...], summary: str) -> None:
    """Register a backend so ``make_model("KIND:ARG")`` calls ``factory(ARG, options)``;
    ``factory`` is the function or, imported only when needed, its ``module:factory``."""
    if not kind.isidentifier():
        raise UsageError(f"a model backend kind must be an identifier, not {kind!r}")
    target = factory if isinstance(factory, str) else f"{factory.__module__}:{factory.__qualname__}"
    BACKENDS.register(kind, target, summary)
    _FORMS[kind] = forms
    _GIVEN.pop(kind, None)
    if not isinstance(factory, str):
        _GIVEN[kind] = factory


def unregister(kind: str) -> None:
    """Forget a backend (a test's own, say)."""
    BACKENDS.entries.pop(kind, None)
    _FORMS.pop(kind, None)
    _GIVEN.pop(kind, None)


def backends() -> list[Backend]:
    """The registered backends, in registration order (nothing is imported)."""
    return [Backend(e.name, _FORMS[e.name], e.summary, e.target) for e in BACKENDS]


def model_forms() -> list[str]:
    """Every spec form (``local``, ``local:PATH.gguf``, ``openai:MODEL``, ...), for help texts."""
    return [form for entry in BACKENDS for form in _FORMS[entry.name]]


known_forms = model_forms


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
        raise UsageError(f"{err}, e.g. 30", param="timeout") from None
    kind, _, arg = spec.partition(":")
    if kind not in BACKENDS:
        raise UsageError(f"{BACKENDS.unknown(kind)}; known forms: {', '.join(model_forms())}",
                         param="model")
    if base_url and kind != "openai":
        raise UsageError(f"a base URL is for OpenAI-compatible servers (openai:MODEL), not for"
                         f" {spec!r}", param="base_url")
    return _factory(kind)(arg, ModelOptions(base_url, cache, transcript, timeout))


def _factory(kind: str) -> Factory:
    """The factory of ``kind``, imported on first use."""
    return _GIVEN.get(kind) or BACKENDS.load(kind)


register("local", "onsite.language.factories:make_local", forms=("local", "local:PATH.gguf"),
         summary="a GGUF model run in process by llama.cpp (default: the embedded SmolLM2-135M)")
register("openai", "onsite.language.factories:make_openai", forms=("openai:MODEL",),
         summary="any OpenAI-compatible server: OpenAI (OPENAI_API_KEY), or vLLM, Ollama,"
         " LM Studio, llama.cpp's server at a base URL / OPENAI_BASE_URL")
register("scripted", "onsite.language.factories:make_scripted",
         forms=("scripted", "scripted:FILE.json"),
         summary="a test double with canned replies (a JSON list of strings)")
