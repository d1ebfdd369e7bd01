"""Loading a GGUF file with llama.cpp: quietly, safely, and with its own chat template."""

from __future__ import annotations

import ctypes
import logging
import threading
from collections.abc import Callable, Iterator
from contextlib import ExitStack, contextmanager
from pathlib import Path
from types import ModuleType
from typing import Any

from onsite.core.documents import JsonObject
from onsite.extras import require

log = logging.getLogger("onsite.language.llama_cpp")
_lock = threading.Lock()
_callback: Any = None


def llama(module: str = "llama_cpp") -> ModuleType:
    """llama-cpp-python's ``module``; missing, a UsageError naming the ``local`` extra."""
    return require(module, "local", "a local model (the embedded one or local:PATH.gguf)")


def quiet_llama() -> None:
    """Route llama.cpp's own log lines to ``logging`` at DEBUG, so none reach the terminal."""
    global _callback
    llama_cpp = llama()

    with _lock:
        if _callback is not None:
            return

        @llama_cpp.llama_log_callback  # type: ignore[untyped-decorator]
        def to_logging(level: int, text: bytes, user_data: ctypes.c_void_p) -> None:
            log.debug("%s", text.decode("utf-8", "replace").rstrip("\n"))

        _callback = to_logging
        llama_cpp.llama_log_set(_callback, ctypes.c_void_p(0))


def _with_fields(original: Callable[[], Any], **fields: Any) -> Callable[[], Any]:
    """A llama.cpp default-parameters function whose result has ``fields`` set."""

    def defaults() -> Any:
        params = original()
        for name, value in fields.items():
            setattr(params, name, value)
        return params

    return defaults


# The extra (repacking, AMX) buffer types crash (SIGSEGV in the AMX matmul) on virtual CPUs
# that advertise AMX, so onsite leaves them off unless asked.
_NO_EXTRA_BUFFERS = {"use_extra_bufts": False}


@contextmanager
def _patched(name: str, **fields: Any) -> Iterator[None]:
    """Within the block, llama.cpp's ``name`` defaults have ``fields`` set (hold ``_lock``)."""
    low = llama("llama_cpp.llama_cpp")

    original = getattr(low, name)
    setattr(low, name, _with_fields(original, **fields))
    try:
        yield
    finally:
        setattr(low, name, original)


def disable_extra_buffers() -> None:
    """For a process that only serves a model: load every model without extra buffer types."""
    low: Any = llama("llama_cpp.llama_cpp")
    low.llama_model_default_params = _with_fields(low.llama_model_default_params,
                                                  **_NO_EXTRA_BUFFERS)


def load_llama(path: Path, *, n_ctx: int, seed: int, n_threads: int | None,
               extra_buffers: bool = False, sequences: int = 1) -> Any:
    """A ``llama_cpp.Llama`` for ``path``, loaded quietly; its context holds ``sequences``
    sequences at once, sharing one KV cache (a prompt evaluated once then serves
    continuations decoded together)."""
    llama_cpp = llama()
    quiet_llama()
    kwargs: JsonObject = {"model_path": str(path), "n_ctx": n_ctx, "seed": seed,
                              "verbose": False, "n_threads": n_threads,
                              "n_threads_batch": n_threads}
    with _lock, ExitStack() as patches:
        if sequences > 1:
            patches.enter_context(_patched("llama_context_default_params",
                                           n_seq_max=sequences, kv_unified=True))
        if not extra_buffers:
            patches.enter_context(_patched("llama_model_default_params", **_NO_EXTRA_BUFFERS))
        return llama_cpp.Llama(**kwargs)


def chat_formatter(llm: Any) -> Callable[[list[dict[str, str]]], str]:
    """The function that renders messages into the model's prompt text (with its template)."""
    llama_chat_format = llama("llama_cpp.llama_chat_format")
    template = llm.metadata.get("tokenizer.chat_template")
    if template is None:
        return lambda messages: str(llama_chat_format.format_chatml(messages=messages).prompt)
    formatter = llama_chat_format.Jinja2ChatFormatter(
        template=template,
        eos_token=_token_text(llm, llm.token_eos()),
        bos_token=_token_text(llm, llm.token_bos()),
        add_generation_prompt=True,
    )
    return lambda messages: str(formatter(messages=messages).prompt)


def _token_text(llm: Any, token: int) -> str:
    """The text of a special token, or "" when the model has none."""
    return "" if token == -1 else str(llm._model.token_get_text(token))


def stop_when(llm: Any, stop: Callable[[], bool]) -> None:
    """Make every completion of ``llm`` end as soon as ``stop()`` is true (checked per token).

    The chat handler calls ``llm.create_completion``; this wraps it on the instance to add a
    stopping criterion, so chat completions stop too (used for call deadlines).
    """
    stopping = llama().StoppingCriteriaList
    original = llm.create_completion

    def create_completion(*args: Any, stopping_criteria: Any = None, **kwargs: Any) -> Any:
        criteria = stopping([*(stopping_criteria or []), lambda ids, logits: stop()])
        return original(*args, stopping_criteria=criteria, **kwargs)

    llm.create_completion = create_completion
