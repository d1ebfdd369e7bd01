"""Every session's (concept, region) assignment, per particle, at O(R) cost per step.

An assignment is final once it leaves the fixed-lag window. Final assignments are stored
indexed by the particles of their time; each resampling records the parents of the new
particles. At the end the best particle's ancestry is traced back once, so resampling never
copies the history (the per-step cost stays flat).
"""

from __future__ import annotations

from collections.abc import Iterable

import numpy as np

from onsite.spatial_concepts.arrays import Index


class AssignmentHistory:
    """Final assignments of the sessions that left the lag window, and the resampling ancestry."""

    def __init__(self) -> None:
        self._concepts: list[Index] = []
        self._regions: list[Index] = []
        self._generation: list[int] = []
        self._parents: list[Index] = []

    def finalise(self, c: Index, k: Index) -> None:
        """The assignment of the oldest session, as it leaves the window (per particle)."""
        self._concepts.append(c.astype(np.int32))
        self._regions.append(k.astype(np.int32))
        self._generation.append(len(self._parents))

    def resampled(self, idx: Index) -> None:
        """Particle r of the new generation is a copy of particle idx[r] of the old one."""
        self._parents.append(idx.astype(np.int32))

    def labels(self, best: int, window: Iterable[tuple[Index, Index]]) -> tuple[Index, Index]:
        """Concept and region slots of every session, in order, for particle ``best``."""
        ancestor = np.empty(len(self._parents) + 1, dtype=np.intp)
        ancestor[-1] = best
        for g in range(len(self._parents) - 1, -1, -1):
            ancestor[g] = self._parents[g][ancestor[g + 1]]
        at = ancestor[np.asarray(self._generation, dtype=np.intp)]
        concepts = [int(c[a]) for c, a in zip(self._concepts, at, strict=True)]
        regions = [int(k[a]) for k, a in zip(self._regions, at, strict=True)]
        for c, k in window:
            concepts.append(int(c[best]))
            regions.append(int(k[best]))
        return np.asarray(concepts, dtype=np.intp), np.asarray(regions, dtype=np.intp)
