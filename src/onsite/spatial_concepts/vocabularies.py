"""The learner's fixed vocabularies: an observation as a centred position and sparse bags.

The spec fixes the word and object vocabularies up front (a vocabulary that grows would
change G and D, the Dirichlet denominators, under the particles' feet): every observation is
turned into ids and counts over them once (``Encoded``), and image features into the
histogram the tables weigh.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np

from onsite.errors import UsageError
from onsite.spatial_concepts.arrays import HEAD, Array, Index
from onsite.spatial_concepts.config import SpatialConceptConfig
from onsite.spatial_concepts.observations import Observation

MAX_FACTORS = 64  # words and objects of a bag scored as rising factorials


@dataclass(frozen=True)
class Encoded:
    """One observation against the fixed vocabularies: centred position and sparse bags."""

    x: Array
    word_ids: Index
    word_counts: Array
    object_ids: Index
    object_counts: Array
    features: Array
    feature_ids: Index = field(default_factory=lambda: np.zeros(0, dtype=np.intp))
    xx: Array = field(init=False)
    region_row: Array = field(init=False, repr=False, compare=False)
    region_loss: Array = field(init=False, repr=False, compare=False)  # -region_row
    _rows: dict[tuple[int, int], tuple[Index, Array, Array]] = field(
        init=False, default_factory=dict, repr=False, compare=False)
    _factors: dict[tuple[int, int, float, float], tuple[Index, Array] | None] = field(
        init=False, default_factory=dict, repr=False, compare=False)

    def __post_init__(self) -> None:
        object.__setattr__(self, "xx", np.outer(self.x, self.x))
        object.__setattr__(self, "region_row", np.concatenate([[1.0], self.x, self.xx.ravel()]))
        object.__setattr__(self, "region_loss", -self.region_row)

    def concept_row(self, vocab: int, objects: int) -> tuple[Index, Array, Array]:
        """The columns and values this observation adds to its concept's row (``HEAD``), and
        the values' negatives (its removal)."""
        key = (vocab, objects)
        if key not in self._rows:
            f = self.features[self.feature_ids] if self.features.size else np.zeros(0)
            cols = np.concatenate([np.arange(HEAD, dtype=np.intp), HEAD + self.word_ids,
                                   HEAD + vocab + self.object_ids,
                                   HEAD + vocab + objects + self.feature_ids]).astype(np.intp)
            sums = [1.0, self.word_counts.sum(), self.object_counts.sum(), f.sum()]
            vals = np.concatenate([sums, self.word_counts, self.object_counts, f])
            self._rows[key] = (cols, vals, -vals)
        return self._rows[key]

    def rising_factors(self, vocab: int, objects: int, beta: float,
                       lambda_o: float) -> tuple[Index, Array] | None:
        """The concept-row columns and offsets of the bags' rising factorials (``tables``).

        A word said ``a`` times adds the factors N_cw + beta + j (j < a) over the word total's
        N_c + G beta + j' (j' < the words' count), and the objects the same: the columns of the
        numerators, then those of the denominators. (None, None) for fractional counts or more
        than MAX_FACTORS of them: their predictive takes Gamma functions.
        """
        key = (vocab, objects, beta, lambda_o)
        if key not in self._factors:
            self._factors[key] = _rising(self, vocab, objects, beta, lambda_o)
        return self._factors[key]


def _rising(obs: Encoded, vocab: int, objects: int, beta: float,
            lambda_o: float) -> tuple[Index, Array] | None:
    """``Encoded.rising_factors`` of one observation, computed (a bag holds a few items)."""
    counts = [*obs.word_counts.tolist(), *obs.object_counts.tolist()]
    if sum(counts) > MAX_FACTORS or any(a < 0 or a != int(a) for a in counts):
        return None
    cols: list[int] = []
    offsets: list[float] = []
    totals: list[int] = []
    sizes: list[float] = []
    bags = ((HEAD, obs.word_ids, obs.word_counts, beta, 1, vocab * beta),
            (HEAD + vocab, obs.object_ids, obs.object_counts, lambda_o, 2, objects * lambda_o))
    for first, ids, bag, prior, total, size in bags:
        said = 0  # items of this bag so far: the j' of its total's factors
        for i, a in zip(ids.tolist(), bag.tolist(), strict=True):
            for j in range(int(a)):
                cols.append(first + i)
                offsets.append(prior + j)
                totals.append(total)
                sizes.append(size + said)
                said += 1
    return np.array(cols + totals, dtype=np.intp), np.array(offsets + sizes, dtype=float)


class Vocabularies:
    """Words, object labels and feature classes (by index), and the frame's origin."""

    def __init__(self, words: Sequence[str], objects: Sequence[str], features: int,
                 origin: Array, config: SpatialConceptConfig) -> None:
        self.words = list(dict.fromkeys(words))
        self.objects = list(dict.fromkeys(objects))
        self.features = features
        self.origin = origin
        self.config = config
        self._word_ix = {w: i for i, w in enumerate(self.words)}
        self._object_ix = {o: i for i, o in enumerate(self.objects)}

    @property
    def sizes(self) -> tuple[int, int, int]:
        """G, D, F: the sizes of the word, object and feature vocabularies."""
        return len(self.words), len(self.objects), self.features

    def encode(self, obs: Observation) -> Encoded:
        """Centre the position and turn the bags into (ids, counts) over the vocabularies."""
        word_ids, word_counts = _bag(obs.words, self._word_ix, "word")
        object_ids, object_counts = _bag(obs.objects, self._object_ix, "object")
        features, feature_ids = self._features(obs)
        x = np.array([obs.x, obs.y]) - self.origin
        return Encoded(x, word_ids, word_counts, object_ids, object_counts, features, feature_ids)

    def _features(self, obs: Observation) -> tuple[Array, Index]:
        """The histogram scaled to ``feature_weight`` counts, tails below ``feature_floor`` cut."""
        f = np.asarray(obs.features or [], dtype=float)
        if f.size != self.features:
            raise UsageError(f"observation has {f.size} features; this learner expects "
                             f"{self.features}")
        total = f.sum()
        if f.size == 0 or total <= 0:
            return np.zeros(f.size), np.zeros(0, dtype=np.intp)
        share = f / total
        ids = np.flatnonzero(share >= self.config.feature_floor)
        out = np.zeros(f.size)
        out[ids] = share[ids] / share[ids].sum() * self.config.feature_weight
        return out, ids


def feature_prior(cfg: SpatialConceptConfig, size: int,
                  base: Sequence[float] | None) -> Array | None:
    """Dirichlet pseudo-counts per feature class (None: chi for each).

    ``empirical``: one session's weight (``feature_weight``) spread like ``base``, so that a
    concept's features follow its own sessions after a few of them, not the prior.
    """
    if cfg.feature_prior == "uniform" or not size:
        return None
    b = np.full(size, 1.0 / size) if base is None else np.asarray(base, dtype=float)
    if b.size != size or not np.isfinite(b).all() or (b < 0).any() or b.sum() <= 0:
        raise UsageError(f"feature_base must be {size} non-negative numbers with a positive sum")
    b = 0.5 * b / b.sum() + 0.5 / size  # keep every class possible
    out: Array = cfg.feature_weight * b
    return out


def _bag(items: Sequence[str], index: dict[str, int], what: str) -> tuple[Index, Array]:
    """Unique ids and their counts; an item outside the vocabulary is misuse."""
    try:
        ids = [index[w] for w in items]
    except KeyError as err:
        raise UsageError(f"{what} {err.args[0]!r} is not in the learner's vocabulary") from err
    counts = Counter(ids)  # a handful of items: cheaper than np.unique
    uniq = sorted(counts)
    return np.array(uniq, dtype=np.intp), np.array([counts[i] for i in uniq], dtype=float)
