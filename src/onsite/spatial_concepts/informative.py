"""How much each word says about where it was said: its share of I(word; region).

The paper's model treats every word heard as a place name. In real teaching a sentence
carries fillers ("here", "this is", particles) that are said in every place; their counts
outweigh the names. A word's information about the region is, per occurrence,

    I_w = KL(p(k | w) || p(k)) = sum_k p(k | w) log(p(k | w) / p(k)),

whose mean over the word tokens is the mutual information I(W; K). A filler said evenly
everywhere has I_w = 0; a name said in one region of K equal ones has I_w = log K = H(K); a
name said in two of them log(K / 2). The weight ``I_w / H(K)`` (at most 1) scales the word's
counts: fillers count for nothing, names fully, and with one region (nothing to tell apart)
every word keeps its full count, as in the paper. I_w, unlike the entropy of p(k | w), does
not change when a place is cut into several regions: it measures the share of the sessions
whose regions the word is said in (H(K), the same for every word, does change). p(k | w) is
smoothed with one pseudo occurrence spread like p(k), so a word heard once is not taken for
a name on that alone. Which words name places (for naming and listing, not for learning) is
a Bayes factor (``local_words``).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np
from numpy.typing import NDArray
from scipy.special import betaln

from onsite.spatial_concepts.arrays import Array, Index
from onsite.spatial_concepts.vocabularies import Encoded

PSEUDO = 1.0  # occurrences of p(k) mixed into p(k | w)


def word_regions(encoded: Sequence[Encoded], regions: Index,
                 vocab: int) -> tuple[Array, Array, Array]:
    """Under the labels, over the K regions where something was said: word-by-region counts
    (G, K), the sessions of each region in which each word was said (G, K), and the sessions
    with words per region (K,).

    A filler is said in a region as often as somebody speaks there: sessions without words
    (a robot's log between teachings) are not occasions to say one, and counting them made a
    name said only in a region the robot also drove through look like a filler.
    """
    _, k = np.unique(regions, return_inverse=True)
    counts = np.zeros((vocab, int(k.max(initial=0)) + 1))
    said = np.zeros_like(counts)
    spoken = np.zeros(counts.shape[1])
    for e, region in zip(encoded, k, strict=True):
        counts[e.word_ids, region] += e.word_counts
        said[e.word_ids, region] += 1.0
        spoken[region] += e.word_ids.size > 0
    where = spoken > 0
    return counts[:, where], said[:, where], spoken[where]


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


def local_words(said: Array, sessions: Array) -> NDArray[np.bool_]:
    """The words taken as place names: local is likelier than filler (Bayes factor > 1).

    ``said`` (G, K): the sessions of region k in which word w was said, of ``sessions`` (K,).
    A filler is said in a share of the sessions that is the same in every region. A local
    word belongs to some regions, each one with odds 1 / K (one region expected), and is said
    in a share of each of its own and never elsewhere. Each word's sessions are scored under
    both, the shares under uniform Beta priors. A name said only in its regions stays local
    when a sweep cuts its place into a few small ones (scored on occurrences against the
    sessions per region, such a name looked said as often as its regions are visited); a
    word said evenly everywhere is not local.
    """
    if sessions.size < 2:
        return np.ones(said.shape[0], dtype=bool)
    unsaid = sessions - said
    filler = betaln(1.0 + said.sum(axis=1), 1.0 + unsaid.sum(axis=1))
    odds = 1.0 / sessions.size  # a region is the word's with these odds: one in all, expected
    own = betaln(1.0 + said, 1.0 + unsaid) + np.log(odds)  # a share ~ Beta(1, 1)
    elsewhere = np.where(said > 0, -np.inf, np.log1p(-odds))  # never said there
    local = np.logaddexp(own, elsewhere).sum(axis=1)
    out: NDArray[np.bool_] = (said.sum(axis=1) > 0) & (local > filler)
    return out


def place_names(words: Sequence[str], weights: Array, local: NDArray[np.bool_]) -> dict[str, float]:
    """The words taken as place names with their weights, most informative first."""
    ranked = sorted(zip(words, weights.tolist(), local.tolist(), strict=True),
                    key=lambda p: -p[1])
    return {w: round(v, 4) for w, v, keep in ranked if keep}
