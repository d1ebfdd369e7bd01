"""The collapsed log posterior of one assignment of every session, term by term.

The joint of the sessions' concepts C and regions i with every parameter integrated out:

    log p = sum_C [log alpha + log Gamma(n_C) + R(C) + M(C)] + sum_k N(k) + const

- ``R(C) = K_C log gamma + sum_k log Gamma(n_Ck) + log Gamma(gamma) - log Gamma(n_C + gamma)``,
  the regions of C's sessions (K_C of them), whose sequential factors are exactly CRP_I's;
- ``M(C)``: the Dirichlet-multinomial marginals of C's words and objects, and the prequential
  (sequential, in the log's order) weighted-multinomial likelihood of its features, whose
  factors are exactly the online tables' ``weighted_predictive``;
- ``N(k)``: the normal-inverse-Wishart marginal likelihood of region k's positions, whose
  sequential factors are the Student-t predictives of ``tables.student_t``.

Every term is the product of the factors the Gibbs tables use, so a move that changes many
sessions at once is scored on the same model as a move of one.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.special import gammaln

from onsite.spatial_concepts.arrays import Array, Index
from onsite.spatial_concepts.config import SpatialConceptConfig
from onsite.spatial_concepts.vocabularies import Encoded


@dataclass(frozen=True)
class Sessions:
    """Every session's data as rows: positions; word, object and feature counts (sparse)."""

    x: Array  # (n, 2) centred positions
    words: Bags  # over G words
    objects: Bags  # over D object labels
    features: Bags  # over F classes: scaled feature histograms, the classes kept

    @classmethod
    def stack(cls, encoded: Sequence[Encoded], vocab: int, objects: int,
              features: int) -> Sessions:
        """Sparse rows of the encoded sessions, in the log's order."""
        n = len(encoded)
        words = Bags.of([(e.word_ids, e.word_counts) for e in encoded], vocab)
        seen = Bags.of([(e.object_ids, e.object_counts) for e in encoded], objects)
        feats = Bags.of([(e.feature_ids, e.features[e.feature_ids]) if e.features.size
                         else (e.feature_ids[:0], np.zeros(0)) for e in encoded], features)
        return cls(np.array([e.x for e in encoded]).reshape(n, 2), words, seen, feats)


@dataclass(frozen=True)
class Bags:
    """One sparse bag (ids, values) per session, stored flat (compressed rows)."""

    start: Index  # (n + 1,) where each session's entries begin
    ids: Index
    values: Array
    width: int

    @classmethod
    def of(cls, bags: Sequence[tuple[Index, Array]], width: int) -> Bags:
        """The bags of every session, in order."""
        lengths = [ids.size for ids, _ in bags]
        start = np.concatenate([[0], np.cumsum(lengths)]).astype(np.intp)
        ids = np.concatenate([np.zeros(0, dtype=np.intp), *(b[0] for b in bags)])
        values = np.concatenate([np.zeros(0), *(b[1] for b in bags)]).astype(float)
        return cls(start, ids.astype(np.intp), values, width)

    def entries(self, members: Index) -> tuple[Index, Index, Array]:
        """(position in ``members``, id, value) of every entry of the members' bags."""
        lengths = self.start[members + 1] - self.start[members]
        offset = np.cumsum(lengths) - lengths
        at = np.repeat(self.start[members] - offset, lengths) + np.arange(lengths.sum())
        return np.repeat(np.arange(members.size), lengths), self.ids[at], self.values[at]

    def total(self, members: Index) -> Array:
        """The summed bag of the members: one count per id."""
        _, ids, values = self.entries(members)
        return np.bincount(ids, weights=values, minlength=self.width).astype(float)


class Posterior:
    """The terms of the collapsed log posterior for groups of sessions (index arrays)."""

    def __init__(self, sessions: Sessions, cfg: SpatialConceptConfig,
                 feature_prior: Array | None = None) -> None:
        self.s = sessions
        self.cfg = cfg
        size = sessions.features.width
        self._feature_prior = (np.full(size, cfg.chi) if feature_prior is None
                               else np.asarray(feature_prior, dtype=float))
        self._memo: dict[tuple[str, bytes], float] = {}

    def _cached(self, kind: str, key: Index, compute: Callable[[], float]) -> float:
        """``compute()`` once per (kind, group): a search scores the same groups again."""
        at = (kind, key.tobytes())
        if at not in self._memo:
            self._memo[at] = compute()
        return self._memo[at]

    def total(self, concepts: Index, regions: Index) -> float:
        """The log posterior of every session's labels, up to a constant."""
        out = sum(self.concept(m, regions[m]) for m in groups(concepts).values())
        return out + sum(self.region(m) for m in groups(regions).values())

    def concept(self, members: Index, regions: Index) -> float:
        """log alpha + log Gamma(n_C) + R(C) + M(C) of one concept's sessions (in order)."""
        return self.modal(members) + self.regions_of(regions)

    def modal(self, members: Index) -> float:
        """The concept's CRP share and M(C): words, objects and features of its sessions."""
        return self._cached("modal", members, lambda: self._modal(members))

    def _modal(self, members: Index) -> float:
        cfg, s = self.cfg, self.s
        out = np.log(cfg.alpha) + gammaln(members.size)
        out += dm_log_marginal(s.words.total(members), cfg.beta)
        out += dm_log_marginal(s.objects.total(members), cfg.lambda_o)
        if s.features.width:
            out += prequential_features(s.features, members, self._feature_prior)
        return float(out)

    def regions_of(self, regions: Index) -> float:
        """R(C): the CRP_I joint of the regions of one concept's sessions."""
        return self._cached("regions", regions, lambda: self._regions_of(regions))

    def _regions_of(self, regions: Index) -> float:
        gamma = self.cfg.gamma
        counts = np.bincount(regions)
        counts = counts[counts > 0]
        return float(counts.size * np.log(gamma) + gammaln(counts).sum()
                     + gammaln(gamma) - gammaln(regions.size + gamma))

    def region(self, members: Index) -> float:
        """N(k): the NIW marginal likelihood of one region's positions."""
        return self._cached("region", members,
                            lambda: niw_log_marginal(self.s.x[members], self.cfg))


def groups(labels: Index) -> dict[int, Index]:
    """The members of every label in use (sorted session indices), by label in order."""
    if not labels.size:
        return {}
    order = np.argsort(labels, kind="stable")
    ranked = labels[order]
    starts = np.flatnonzero(np.r_[True, ranked[1:] != ranked[:-1]])
    return {int(ranked[i]): part for i, part in zip(starts, np.split(order, starts[1:]),
                                                      strict=True)}


def dm_log_marginal(counts: Array, prior: float) -> float:
    """log of the Dirichlet-multinomial marginal of a bag of counts (sequence probability)."""
    if not counts.size:
        return 0.0
    size = counts.size * prior
    return float(gammaln(size) - gammaln(size + counts.sum())
                 + (gammaln(counts + prior) - gammaln(prior)).sum())


def prequential_features(features: Bags, members: Index, prior: Array) -> float:
    """sum_t sum_j f_tj log p_j(t): each histogram under the posterior mean of those before it.

    Over the stored values only: per class, the sum of the earlier members' values of it.
    """
    row, ids, values = features.entries(members)
    weights = np.bincount(row, weights=values, minlength=members.size)
    earlier = np.cumsum(weights) - weights
    order = np.lexsort((row, ids))
    col, val = ids[order], values[order]
    running = np.cumsum(val) - val
    start = np.searchsorted(col, col)  # first entry of each class, in class order
    before = running - running[start]
    return float((val * np.log(before + prior[col])).sum()
                 - (weights * np.log(earlier + prior.sum())).sum())


def niw_log_marginal(x: Array, cfg: SpatialConceptConfig) -> float:
    """log p(x_1..n) under N(mu, Sigma), (mu, Sigma) ~ NIW(m0, kappa0, V0, nu0), d = 2."""
    n = x.shape[0]
    m0, v0 = np.asarray(cfg.m0), np.asarray(cfg.V0)
    k0, nu0 = cfg.kappa0, cfg.nu0
    kappa, nu = k0 + n, nu0 + n
    mean = (k0 * m0 + x.sum(axis=0)) / kappa
    v_n = v0 + x.T @ x + k0 * np.outer(m0, m0) - kappa * np.outer(mean, mean)
    det_n = max(float(np.linalg.det(v_n)), 1e-12)
    return float(-n * np.log(np.pi) + _log_gamma2(nu / 2.0) - _log_gamma2(nu0 / 2.0)
                 + nu0 / 2.0 * np.log(np.linalg.det(v0)) - nu / 2.0 * np.log(det_n)
                 + np.log(k0 / kappa))


def _log_gamma2(a: float) -> float:
    """log of the bivariate gamma function: log(pi) / 2 + log Gamma(a) + log Gamma(a - 1/2)."""
    return float(0.5 * np.log(np.pi) + gammaln(a) + gammaln(a - 0.5))
