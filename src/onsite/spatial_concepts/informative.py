"""How much each word says about where it was said: its share of I(word; region).

The paper's model treats every word heard as a place name. In real teaching a sentence
carries fillers ("here", "this is", particles) that are said in every place; their counts
outweigh the names. A word's information about the region is, per occurrence,

    I_w = KL(p(k | w) || p(k)) = sum_k p(k | w) log(p(k | w) / p(k)),

whose mean over the word tokens is the mutual information I(W; K). A filler said evenly
everywhere has I_w = 0; a name said in one region of K equal ones has I_w = log K = H(K); a
name said in two of them log(K / 2). The weight ``I_w / H(K)`` (at most 1) scales the word's
counts: fillers count for nothing, names fully, and with one region (nothing to tell apart)
every word keeps its full count, as in the paper. A word whose weight is at least 1/2 is
taken as a place name: spread evenly over m of K equal regions it has 1 - log m / log K,
so a name is said in at most sqrt(K) of them (3 of 9). p(k | w) is smoothed with one pseudo
occurrence spread like p(k), so a word heard once is not taken for a name on that alone.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from onsite.spatial_concepts.state import Array, Encoded, Index

PSEUDO = 1.0  # occurrences of p(k) mixed into p(k | w)
NAME_SHARE = 0.5  # I_w / H(K) of a place name: said in at most sqrt(K) of K equal regions


def word_information(encoded: Sequence[Encoded], regions: Index, vocab: int) -> Array:
    """Each word's weight I_w / H(K) in [0, 1] under the sessions' region labels."""
    if not encoded:
        return np.ones(vocab)
    _, k = np.unique(regions, return_inverse=True)
    counts = np.zeros((vocab, int(k.max()) + 1))
    for e, region in zip(encoded, k, strict=True):
        counts[e.word_ids, region] += e.word_counts
    return weights_from_counts(counts, np.bincount(k).astype(float))


def weights_from_counts(counts: Array, sessions: Array) -> Array:
    """I_w / H(K) from word-by-region counts (G, K) and the sessions per region (K,)."""
    p_k = sessions / sessions.sum()
    entropy = float(-(p_k * np.log(p_k)).sum())
    if entropy <= 0:
        return np.ones(counts.shape[0])
    p_kw = (counts + PSEUDO * p_k) / (counts.sum(axis=1, keepdims=True) + PSEUDO)
    kl = (p_kw * np.log(p_kw / p_k)).sum(axis=1)
    out: Array = np.clip(kl / entropy, 0.0, 1.0)
    return out


def weigh(enc: Encoded, weights: Array) -> Encoded:
    """The session with each word's count scaled by its weight."""
    return replace(enc, word_counts=enc.word_counts * weights[enc.word_ids])


def place_names(words: Sequence[str], weights: Array) -> dict[str, float]:
    """The words taken as place names (weight >= ``NAME_SHARE``), most informative first."""
    ranked = sorted(zip(words, weights.tolist(), strict=True), key=lambda p: -p[1])
    return {w: round(v, 4) for w, v in ranked if v >= NAME_SHARE}
