"""Loading a GGUF file with llama.cpp: quietly, safely, and with its own chat template."""

from __future__ import annotations

import ctypes
import logging
import threading
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

log = logging.getLogger("onsite.language.llama_cpp")
_lock = threading.Lock()
_callback: Any = None


def quiet_llama() -> None:
    """Route llama.cpp's own log lines to ``logging`` at DEBUG, so none reach the terminal."""
    global _callback
    import llama_cpp

    with _lock:
        if _callback is not None:
            return

        @llama_cpp.llama_log_callback  # type: ignore[untyped-decorator]
        def to_logging(level: int, text: bytes, user_data: ctypes.c_void_p) -> None:
            log.debug("%s", text.decode("utf-8", "replace").rstrip("\n"))

        _callback = to_logging
        llama_cpp.llama_log_set(_callback, ctypes.c_void_p(0))


def _safe_defaults(original: Callable[[], Any]) -> Callable[[], Any]:
    """llama.cpp's default model parameters with the extra (repacking, AMX) buffer types off.

    Those buffers crash (SIGSEGV in the AMX matmul) on virtual CPUs that advertise AMX,
    so onsite leaves them off unless asked.
    """

    def defaults() -> Any:
        params = original()
        params.use_extra_bufts = False
        return params

    return defaults


@contextmanager
def _patched_model_defaults() -> Iterator[None]:
    """Within the block, models load without the extra buffer types (hold ``_lock``)."""
    import llama_cpp.llama_cpp as low

    original = low.llama_model_default_params
    low.llama_model_default_params = _safe_defaults(original)
    try:
        yield
    finally:
        low.llama_model_default_params = original


def disable_extra_buffers() -> None:
    """For a process that only serves a model: load every model without extra buffer types."""
    import llama_cpp.llama_cpp as low

    low.llama_model_default_params = _safe_defaults(low.llama_model_default_params)


def _context_defaults(original: Callable[[], Any], sequences: int) -> Callable[[], Any]:
    """llama.cpp's default context parameters with room for ``sequences`` sequences that
    share one KV cache (so a prompt evaluated once serves continuations decoded together)."""

    def defaults() -> Any:
        params = original()
        params.n_seq_max = sequences
        params.kv_unified = True
        return params

    return defaults


@contextmanager
def _with_sequences(sequences: int) -> Iterator[None]:
    """Within the block, contexts are made for ``sequences`` sequences (1: llama.cpp's own)."""
    import llama_cpp.llama_cpp as low

    original = low.llama_context_default_params
    if sequences > 1:
        low.llama_context_default_params = _context_defaults(original, sequences)
    try:
        yield
    finally:
        low.llama_context_default_params = original


def load_llama(path: Path, *, n_ctx: int, seed: int, n_threads: int | None,
               extra_buffers: bool = False, sequences: int = 1) -> Any:
    """A ``llama_cpp.Llama`` for ``path``, loaded quietly; its context holds ``sequences``
    sequences at once (for scoring continuations in parallel)."""
    import llama_cpp

    quiet_llama()
    kwargs: dict[str, Any] = {"model_path": str(path), "n_ctx": n_ctx, "seed": seed,
                              "verbose": False, "n_threads": n_threads,
                              "n_threads_batch": n_threads}
    with _lock, _with_sequences(sequences):
        if extra_buffers:
            return llama_cpp.Llama(**kwargs)
        with _patched_model_defaults():
            return llama_cpp.Llama(**kwargs)


def chat_formatter(llm: Any) -> Callable[[list[dict[str, str]]], str]:
    """The function that renders messages into the model's prompt text (with its template)."""
    from llama_cpp import llama_chat_format

    template = llm.metadata.get("tokenizer.chat_template")
    if template is None:
        return lambda messages: str(llama_chat_format.format_chatml(messages=messages).prompt)
    formatter = llama_chat_format.Jinja2ChatFormatter(
        template=template,
        eos_token=_token_text(llm, llm.token_eos()),
        bos_token=_token_text(llm, llm.token_bos()),
        add_generation_prompt=True,
    )
    return lambda messages: str(formatter(messages=messages).prompt)  # type: ignore[arg-type]


def _token_text(llm: Any, token: int) -> str:
    """The text of a special token, or "" when the model has none."""
    return "" if token == -1 else str(llm._model.token_get_text(token))


def stop_when(llm: Any, stop: Callable[[], bool]) -> None:
    """Make every completion of ``llm`` end as soon as ``stop()`` is true (checked per token).

    The chat handler calls ``llm.create_completion``; this wraps it on the instance to add a
    stopping criterion, so chat completions stop too (used for call deadlines).
    """
    from llama_cpp import StoppingCriteriaList

    original = llm.create_completion

    def create_completion(*args: Any, stopping_criteria: Any = None, **kwargs: Any) -> Any:
        criteria = StoppingCriteriaList([*(stopping_criteria or []), lambda ids, logits: stop()])
        return original(*args, stopping_criteria=criteria, **kwargs)

    llm.create_completion = create_completion
