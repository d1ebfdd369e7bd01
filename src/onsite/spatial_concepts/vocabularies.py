"""The learner's fixed vocabularies: an observation as a centred position and sparse bags.

The spec fixes the word and object vocabularies up front (a vocabulary that grows would
change G and D, the Dirichlet denominators, under the particles' feet): every observation is
turned into ids and counts over them once (``Encoded``), and image features into the
histogram the tables weigh.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Sequence

import numpy as np

from onsite.errors import UsageError
from onsite.spatial_concepts.config import SpatialConceptConfig
from onsite.spatial_concepts.observations import Observation
from onsite.spatial_concepts.state import Array, Encoded, Index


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
