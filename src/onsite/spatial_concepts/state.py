"""Particle state: incremental sufficient statistics for R particles in padded numpy arrays.

Concept slots (axis L) and region slots (axis K) are padded; a slot is in use while its
count is positive. The first free slot of a particle stands for "a new concept/region",
so labels stay dense and emptied labels drop out. Arrays grow by doubling when a particle
runs out of free slots.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from onsite.spatial_concepts.arrays import HEAD, REGION, Array, Index

if TYPE_CHECKING:
    from onsite.spatial_concepts.vocabularies import Encoded


@dataclass
class ParticleState:
    """Sufficient statistics of every particle (see the spec's list), in two padded arrays.

    ``concept`` (R, L, 4 + G + D + F) holds per concept n_c, its word, object and feature
    totals, then N_cw, N_co and the feature sums; ``region`` (R, K, 7) per region n_k,
    sum x and sum x x^T. One observation then updates each with one indexed addition; the
    named statistics are views into them.
    """

    concept: Array
    n_ck: Array  # (R, L, K) observations per (concept, region)
    region: Array
    sizes: tuple[int, int, int]  # G, D, F
    log_weights: Array = field(init=False)
    rows: Index = field(init=False, repr=False)  # particle indices 0..R-1

    def __post_init__(self) -> None:
        self.log_weights = np.zeros(self.concept.shape[0])
        self.rows = np.arange(self.concept.shape[0])

    @classmethod
    def empty(cls, particles: int, vocab: int, objects: int, features: int) -> ParticleState:
        """No observations yet; four concept and region slots to start with."""
        r, slots = particles, 4
        return cls(concept=np.zeros((r, slots, HEAD + vocab + objects + features)),
                   n_ck=np.zeros((r, slots, slots)), region=np.zeros((r, slots, REGION)),
                   sizes=(vocab, objects, features))

    @classmethod
    def from_labels(cls, concepts: Index, regions: Index, encoded: Sequence[Encoded],
                    sizes: tuple[int, int, int]) -> ParticleState:
        """One particle holding every session under dense labels, with a free slot of each.

        Summed in the sessions' order with one ``bincount`` per array: the same sums, to the
        bit, as adding the sessions one by one."""
        state = cls.empty(1, *sizes)
        extra_c = int(concepts.max(initial=-1)) + 2 - state.concept.shape[1]
        extra_k = int(regions.max(initial=-1)) + 2 - state.region.shape[1]
        state._grow(max(extra_c, 0), max(extra_k, 0))
        if not len(encoded):
            return state
        _, slots, width = state.concept.shape
        rows = [e.concept_row(sizes[0], sizes[1]) for e in encoded]
        lengths = np.array([r[0].size for r in rows])
        cols = np.concatenate([r[0] for r in rows]) + np.repeat(concepts * width, lengths)
        values = np.concatenate([r[1] for r in rows])
        state.concept[0] = np.bincount(cols, values, slots * width).reshape(slots, width)
        k_slots = state.region.shape[1]
        state.n_ck[0] = np.bincount(concepts * k_slots + regions,
                                    minlength=slots * k_slots).reshape(slots, k_slots)
        region_rows = np.array([e.region_row for e in encoded])
        for j in range(REGION):
            state.region[0, :, j] = np.bincount(regions, region_rows[:, j], k_slots)
        return state

    @property
    def n_c(self) -> Array:
        """(R, L) observations per concept."""
        return self.concept[..., 0]

    @property
    def word_totals(self) -> Array:
        """(R, L) word counts per concept, N_c."""
        return self.concept[..., 1]

    @property
    def object_totals(self) -> Array:
        """(R, L) object counts per concept."""
        return self.concept[..., 2]

    @property
    def feature_totals(self) -> Array:
        """(R, L) feature sums per concept."""
        return self.concept[..., 3]

    @property
    def words(self) -> Array:
        """(R, L, G) word counts N_cw."""
        return self.concept[..., HEAD:HEAD + self.sizes[0]]

    @property
    def objects(self) -> Array:
        """(R, L, D) object counts N_co."""
        g, d, _ = self.sizes
        return self.concept[..., HEAD + g:HEAD + g + d]

    @property
    def features(self) -> Array:
        """(R, L, F) feature sums."""
        g, d, _ = self.sizes
        return self.concept[..., HEAD + g + d:]

    @property
    def n_k(self) -> Array:
        """(R, K) observations per region."""
        return self.region[..., 0]

    @property
    def sx(self) -> Array:
        """(R, K, 2) sum of positions."""
        return self.region[..., 1:3]

    @property
    def sxx(self) -> Array:
        """(R, K, 2, 2) sum of outer products."""
        r, k, _ = self.region.shape
        return self.region[..., 3:7].reshape(r, k, 2, 2)

    def ensure_free(self) -> None:
        """Grow the concept or region axis when some particle has no free slot left."""
        if not (self.n_c[:, -1].any() or self.n_k[:, -1].any()):
            return  # a full particle uses its last slot too
        full_c = bool((self.n_c > 0).all(axis=1).any())
        full_k = bool((self.n_k > 0).all(axis=1).any())
        if full_c or full_k:
            self._grow(self.concept.shape[1] if full_c else 0,
                       self.region.shape[1] if full_k else 0)

    def _grow(self, concepts: int, regions: int) -> None:
        """Append free concept and region slots."""
        self.concept = _pad(self.concept, 1, concepts)
        self.n_ck = _pad(_pad(self.n_ck, 1, concepts), 2, regions)
        self.region = _pad(self.region, 1, regions)

    def add(self, c: Index, k: Index, obs: Encoded, sign: float = 1.0) -> None:
        """Add (sign > 0) or remove (sign < 0) one observation assigned to (c[r], k[r])."""
        _, slots, width = self.concept.shape
        at_c = self.rows * slots + c  # (particle, concept) and (particle, region) pairs, flat
        at_k = self.rows * self.region.shape[1] + k
        cols, gain, loss = obs.concept_row(self.sizes[0], self.sizes[1])
        concept = self.concept.reshape(-1)  # the arrays are C-contiguous: views
        concept[(at_c * width)[:, None] + cols] += gain if sign > 0 else loss
        self.n_ck.reshape(-1)[at_c * self.n_ck.shape[2] + k] += sign
        region = self.region.reshape(-1, REGION)
        region[at_k] += obs.region_row if sign > 0 else obs.region_loss
        if sign < 0:
            self._clear_emptied(at_c, at_k)

    def _clear_emptied(self, at_c: Index, at_k: Index) -> None:
        """Zero float residue in slots that just emptied, so they are exact priors again."""
        concept = self.concept.reshape(-1, self.concept.shape[2])
        region = self.region.reshape(-1, REGION)
        n_c, n_k = concept[at_c, 0], region[at_k, 0]
        if min(n_c.min(), n_k.min()) <= 0:
            concept[at_c[n_c <= 0]] = 0.0
            region[at_k[n_k <= 0]] = 0.0

    def select(self, idx: Index) -> None:
        """Replace the particles by copies of ``idx`` (resampling); weights reset to equal."""
        self.concept, self.n_ck, self.region = self.concept[idx], self.n_ck[idx], self.region[idx]
        self.log_weights = np.zeros(idx.shape[0])
        self.rows = np.arange(idx.shape[0])


def _pad(a: Array, axis: int, extra: int) -> Array:
    """``a`` with ``extra`` zero slots appended along ``axis``."""
    if not extra:
        return a
    width = [(0, 0)] * a.ndim
    width[axis] = (0, extra)
    return np.pad(a, width)
