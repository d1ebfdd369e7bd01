"""Particle state: incremental sufficient statistics for R particles in padded numpy arrays.

Concept slots (axis L) and region slots (axis K) are padded; a slot is in use while its
count is positive. The first free slot of a particle stands for "a new concept/region",
so labels stay dense and emptied labels drop out. Arrays grow by doubling when a particle
runs out of free slots.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

Array = NDArray[np.float64]
Index = NDArray[np.intp]
Mask = NDArray[np.bool_]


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

    def __post_init__(self) -> None:
        object.__setattr__(self, "xx", np.outer(self.x, self.x))


@dataclass
class ParticleState:
    """Sufficient statistics of every particle (see the spec's list)."""

    n_c: Array  # (R, L) observations per concept
    n_ck: Array  # (R, L, K) observations per (concept, region)
    n_k: Array  # (R, K) observations per region
    sx: Array  # (R, K, 2) sum of positions
    sxx: Array  # (R, K, 2, 2) sum of outer products
    words: Array  # (R, L, G) word counts N_cw
    objects: Array  # (R, L, D) object counts N_co
    features: Array  # (R, L, F) feature sums
    log_weights: Array = field(init=False)

    def __post_init__(self) -> None:
        self.log_weights = np.zeros(self.n_c.shape[0])

    @classmethod
    def empty(cls, particles: int, vocab: int, objects: int, features: int) -> ParticleState:
        """No observations yet; four concept and region slots to start with."""
        r, slots = particles, 4
        return cls(
            n_c=np.zeros((r, slots)), n_ck=np.zeros((r, slots, slots)), n_k=np.zeros((r, slots)),
            sx=np.zeros((r, slots, 2)), sxx=np.zeros((r, slots, 2, 2)),
            words=np.zeros((r, slots, vocab)), objects=np.zeros((r, slots, objects)),
            features=np.zeros((r, slots, features)),
        )

    @classmethod
    def from_labels(cls, concepts: Index, regions: Index, encoded: Sequence[Encoded],
                    sizes: tuple[int, int, int]) -> ParticleState:
        """One particle holding every session under dense labels, with a free slot of each."""
        state = cls.empty(1, *sizes)
        extra_c = int(concepts.max(initial=-1)) + 2 - state.n_c.shape[1]
        extra_k = int(regions.max(initial=-1)) + 2 - state.n_k.shape[1]
        for name in ("n_c", "n_ck", "words", "objects", "features"):
            setattr(state, name, _pad(getattr(state, name), 1, max(extra_c, 0)))
        state.n_ck = _pad(state.n_ck, 2, max(extra_k, 0))
        for name in ("n_k", "sx", "sxx"):
            setattr(state, name, _pad(getattr(state, name), 1, max(extra_k, 0)))
        for t, enc in enumerate(encoded):
            state.add(concepts[t:t + 1], regions[t:t + 1], enc)
        return state

    @property
    def rows(self) -> Index:
        """Particle indices 0..R-1."""
        return np.arange(self.n_c.shape[0])

    def ensure_free(self) -> None:
        """Grow the concept or region axis when some particle has no free slot left."""
        if (self.n_c > 0).all(axis=1).any():
            pad = self.n_c.shape[1]
            for name in ("n_c", "n_ck", "words", "objects", "features"):
                setattr(self, name, _pad(getattr(self, name), 1, pad))
        if (self.n_k > 0).all(axis=1).any():
            pad = self.n_k.shape[1]
            self.n_ck = _pad(self.n_ck, 2, pad)
            for name in ("n_k", "sx", "sxx"):
                setattr(self, name, _pad(getattr(self, name), 1, pad))

    def add(self, c: Index, k: Index, obs: Encoded, sign: float = 1.0) -> None:
        """Add (sign=+1) or remove (sign=-1) one observation assigned to (c[r], k[r])."""
        r = self.rows
        self.n_c[r, c] += sign
        self.n_ck[r, c, k] += sign
        self.n_k[r, k] += sign
        self.sx[r, k] += sign * obs.x
        self.sxx[r, k] += sign * obs.xx
        if obs.word_ids.size:
            self.words[r[:, None], c[:, None], obs.word_ids[None, :]] += sign * obs.word_counts
        if obs.object_ids.size:
            at = (r[:, None], c[:, None], obs.object_ids[None, :])
            self.objects[at] += sign * obs.object_counts
        if obs.features.size:
            self.features[r, c] += sign * obs.features
        if sign < 0:
            self._clear_emptied(c, k)

    def _clear_emptied(self, c: Index, k: Index) -> None:
        """Zero float residue in slots that just emptied, so they are exact priors again."""
        r = self.rows
        gone_c = self.n_c[r, c] <= 0
        if gone_c.any():
            self.features[r[gone_c], c[gone_c]] = 0.0
        gone_k = self.n_k[r, k] <= 0
        if gone_k.any():
            self.sx[r[gone_k], k[gone_k]] = 0.0
            self.sxx[r[gone_k], k[gone_k]] = 0.0

    def select(self, idx: Index) -> None:
        """Replace the particles by copies of ``idx`` (resampling); weights reset to equal."""
        for name in ("n_c", "n_ck", "n_k", "sx", "sxx", "words", "objects", "features"):
            setattr(self, name, getattr(self, name)[idx])
        self.log_weights = np.zeros(idx.shape[0])


def _pad(a: Array, axis: int, extra: int) -> Array:
    """``a`` with ``extra`` zero slots appended along ``axis``."""
    width = [(0, 0)] * a.ndim
    width[axis] = (0, extra)
    return np.pad(a, width)
