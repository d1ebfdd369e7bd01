"""Scoring continuations with llama.cpp: the prompt is evaluated once and shared by all of them.

After the prompt (the prefix) is in the KV cache, the continuations are decoded right after it:
by default all in one batch, each in a sequence of its own that shares the prefix's cache cells
(so one decode serves every continuation); else one after the other, with the cache cut back to
the prefix for the next. The first continuation token is scored from the prefix's last logits,
the others from the batch's.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

Logits = npt.NDArray[np.float64]


def score_continuations(
    llm: Any, prefix: list[int], options: Sequence[list[int]], *, reuse: bool = True,
    parallel: bool = True, check: Callable[[], None] | None = None,
) -> tuple[list[float], int]:
    """Sum of token log-probs of each option after ``prefix``, and the tokens evaluated.

    With ``parallel`` (and a context with room for several sequences) the options are decoded
    together; with ``reuse=False`` the prefix is evaluated afresh for every option (the slow
    baseline). ``check`` runs before each decode (it raises to stop, e.g. at a deadline).
    """
    if not prefix or not all(options):
        raise ValueError("the prompt and every continuation must have at least one token")
    if reuse and parallel and max_sequences(llm) > 1:
        return _score_parallel(llm, prefix, options, check)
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


def max_sequences(llm: Any) -> int:
    """How many sequences the model's context holds at once (1 unless it was made for more)."""
    return int(getattr(llm.context_params, "n_seq_max", 1))


def _score_parallel(llm: Any, prefix: list[int], options: Sequence[list[int]],
                    check: Callable[[], None] | None) -> tuple[list[float], int]:
    """All options after one evaluation of ``prefix``, decoded in as few batches as fit."""
    if check is not None:
        check()
    first, evaluated = _eval_prefix(llm, prefix, fresh=False)
    scores = [float(first[tokens[0]]) for tokens in options]
    for chunk in _chunks(options, llm.n_batch, max_sequences(llm) - 1):
        if check is not None:
            check()
        for i, total in _decode_parallel(llm, len(prefix), [(i, options[i]) for i in chunk]):
            scores[i] += total
        evaluated += sum(len(options[i]) - 1 for i in chunk)
    return scores, evaluated


def _chunks(options: Sequence[list[int]], tokens: int, sequences: int) -> list[list[int]]:
    """Indices of the options that need a decode (two tokens or more), grouped so that each
    group has at most ``sequences`` options and ``tokens`` tokens to decode."""
    groups: list[list[int]] = []
    size = 0
    for i, option in enumerate(options):
        need = len(option) - 1
        if need == 0:
            continue
        if need > tokens:
            raise ValueError(f"a continuation may have at most {tokens} tokens")
        if not groups or len(groups[-1]) == sequences or size + need > tokens:
            groups.append([])
            size = 0
        groups[-1].append(i)
        size += need
    return groups


def _decode_parallel(llm: Any, n_past: int,
                     group: list[tuple[int, list[int]]]) -> list[tuple[int, float]]:
    """Decode each option of ``group`` (but its last token) in its own sequence after the
    ``n_past`` prefix tokens of sequence 0; the summed log-probs of tokens 2.. of each."""
    ctx, batch = llm._ctx, llm._batch.batch
    batch.n_tokens = 0
    rows: list[tuple[int, int]] = []
    for seq, (i, tokens) in enumerate(group, start=1):
        ctx.kv_cache_seq_cp(0, seq, 0, n_past)
        for j, token in enumerate(tokens[:-1]):
            k = batch.n_tokens
            batch.token[k], batch.pos[k], batch.logits[k] = token, n_past + j, True
            batch.seq_id[k][0], batch.n_seq_id[k] = seq, 1
            rows.append((i, j + 1))
            batch.n_tokens += 1
    try:
        ctx.decode(llm._batch)
        n_vocab = llm.n_vocab()
        totals = dict.fromkeys((i for i, _ in group), 0.0)
        tokens_of = dict(group)
        for row, (i, j) in enumerate(rows):
            logits = np.ctypeslib.as_array(ctx.get_logits_ith(row), shape=(n_vocab,))
            totals[i] += float(log_softmax(logits)[tokens_of[i][j]])
    finally:
        for seq in range(1, len(group) + 1):
            ctx.kv_cache_seq_rm(seq, -1, -1)
    return list(totals.items())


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
