"""Scoring continuations with llama.cpp: the prompt is evaluated once and shared by all of them.

After the prompt (the prefix) is in the KV cache, each continuation is decoded as one batch
right after it, and the cache is cut back to the prefix for the next one. The first
continuation token is scored from the prefix's last logits, the others from the batch's.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

Logits = npt.NDArray[np.float64]


def score_continuations(
    llm: Any, prefix: list[int], options: Sequence[list[int]], *, reuse: bool = True,
    check: Callable[[], None] | None = None,
) -> tuple[list[float], int]:
    """Sum of token log-probs of each option after ``prefix``, and the tokens evaluated.

    With ``reuse=False`` the prefix is evaluated afresh for every option (the slow baseline).
    ``check`` runs before each option (it raises to stop, e.g. at a deadline).
    """
    if not prefix or not all(options):
        raise ValueError("the prompt and every continuation must have at least one token")
    evaluated = 0
    first: Logits | None = None
    scores: list[float] = []
    for tokens in options:
        if check is not None:
            check()
        if first is None or not reuse:
            first, count = _eval_prefix(llm, prefix, fresh=not reuse)
            evaluated += count
        logprob, count = _continuation_logprob(llm, len(prefix), first, tokens)
        scores.append(logprob)
        evaluated += count
    return scores, evaluated


def log_softmax(logits: npt.NDArray[Any]) -> Logits:
    """Log-probabilities from logits, computed stably in float64."""
    values = logits.astype(np.float64)
    top = float(values.max())
    return values - (top + float(np.log(np.exp(values - top).sum())))


def _eval_prefix(llm: Any, prefix: list[int], *, fresh: bool) -> tuple[Logits, int]:
    """Evaluate ``prefix`` (keeping what the cache already holds unless ``fresh``).

    Returns the next-token log-probs after it and how many tokens were evaluated.
    """
    keep = 0 if fresh else _common_length(llm.input_ids[: llm.n_tokens], prefix)
    keep = min(keep, len(prefix) - 1)
    llm.n_tokens = keep
    llm.eval(prefix[keep:])
    last = np.ctypeslib.as_array(llm._ctx.get_logits_ith(-1), shape=(llm.n_vocab(),))
    return log_softmax(last), len(prefix) - keep


def _continuation_logprob(
    llm: Any, n_past: int, first: Logits, tokens: list[int]
) -> tuple[float, int]:
    """log P(tokens | prefix of length ``n_past``); the cache is cut back to the prefix after."""
    total = float(first[tokens[0]])
    if len(tokens) > 1:
        rows = _decode_rows(llm, tokens[:-1], n_past)
        for row, token in zip(rows, tokens[1:], strict=True):
            total += float(log_softmax(row)[token])
    llm.n_tokens = n_past
    return total, len(tokens) - 1


def _decode_rows(llm: Any, tokens: list[int], n_past: int) -> list[npt.NDArray[np.float32]]:
    """Decode ``tokens`` after ``n_past`` cached ones in one batch; the logits of each."""
    if len(tokens) > llm.n_batch:
        raise ValueError(f"a continuation may have at most {llm.n_batch} tokens")
    llm._ctx.kv_cache_seq_rm(-1, n_past, -1)
    llm._batch.set_batch(batch=tokens, n_past=n_past, logits_all=True)
    llm._ctx.decode(llm._batch)
    n_vocab = llm.n_vocab()
    return [
        np.ctypeslib.as_array(llm._ctx.get_logits_ith(i), shape=(n_vocab,)).copy()
        for i in range(len(tokens))
    ]


def _common_length(done: Sequence[int], wanted: Sequence[int]) -> int:
    """How many leading tokens two sequences share."""
    count = 0
    for a, b in zip(done, wanted, strict=False):
        if a != b:
            break
        count += 1
    return count
