"""The joint table log T[r, c, k] of one observation, for all particles at once (log space).

log T = log CRP_C(c) + log CRP_I(k | c) + log t_k(x) + log P_S(S | c) + log P_O(o | c)
        [+ log P_F(f | c)], over used slots plus each particle's first free ("new") slot.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np
from scipy.special import gammaln

from onsite.spatial_concepts.arrays import Array, Index
from onsite.spatial_concepts.config import SpatialConceptConfig
from onsite.spatial_concepts.state import ParticleState
from onsite.spatial_concepts.vocabularies import Encoded

NEG = -np.inf
MAX_PRODUCT = 16  # factors of a predictive taken as one product (no overflow or underflow)
LOG_2PI = math.log(2.0 * math.pi)
MIN_PRODUCT_PRIOR = 1e-3  # smallest pseudo-count of such a product (each factor > 1e-3 / N)
FLAT_TABLE = 64  # (concept, region) cells up to which a table is sampled whole (fewer calls)
TINY = float(np.finfo(float).tiny)


def log_table(state: ParticleState, obs: Encoded, total: float, cfg: SpatialConceptConfig,
              feature_prior: Array | None = None) -> Array:
    """The (R, L, K) log joint predictive of ``obs`` under each particle's statistics.

    ``feature_prior``: Dirichlet pseudo-counts per feature class (default ``chi`` each).
    ``log(table) + scale`` of ``joint_table``, -inf where the table is zero.
    """
    table, scale = joint_table(state, obs, total, cfg, feature_prior)
    out: Array = np.log(table, out=np.full(table.shape, NEG), where=table > 0)
    return out + scale[:, None, None]


def joint_table(state: ParticleState, obs: Encoded, total: float, cfg: SpatialConceptConfig,
                feature_prior: Array | None = None) -> tuple[Array, Array]:
    """The joint predictive T[r] = exp(scale[r]) * table[r], as a (R, L, K) table and (R,) scales.

    The product of ``joint_factors``: two multiplications and no logarithm.
    """
    f = joint_factors(state, obs, total, cfg, feature_prior)
    out = f.pairs * f.concept[:, :, None]
    out *= f.region[:, None, :]
    return out, f.scale


class Factors(NamedTuple):
    """T[r, c, k] = exp(scale[r]) * pairs[r, c, k] * concept[r, c] * region[r, k]."""

    concept: Array  # (R, L)
    pairs: Array  # (R, L, K)
    region: Array  # (R, K)
    scale: Array  # (R,)

    def sample(self, u: Array) -> tuple[Index, Index, Array]:
        """(c, k) of every particle at ``u`` (uniform in [0, 1)) of its table's mass, and the
        mass. A table of at most ``FLAT_TABLE`` cells is summed whole; a larger one is not
        built: the concept is drawn by its row's sum (the pair counts times the region factor,
        one matrix product), then the region within that row."""
        _, slots, regions = self.pairs.shape
        if slots * regions <= FLAT_TABLE:
            return self._sample_whole(u)
        rows = np.arange(self.concept.shape[0])
        sums = np.matmul(self.pairs, self.region[:, :, None])[:, :, 0]
        sums *= self.concept
        cum = np.cumsum(sums, axis=1)
        mass = cum[:, -1]
        at = u * mass
        c = np.minimum((cum < at[:, None]).sum(axis=1), slots - 1)
        before = np.where(c > 0, cum[rows, c - 1], 0.0)
        row = self.pairs[rows, c] * self.concept[rows, c][:, None]
        row *= self.region
        within = np.cumsum(row, axis=1)
        left = np.minimum(np.maximum(at - before, TINY), within[:, -1])
        k = (within < left[:, None]).sum(axis=1)
        return c, k, mass

    def _sample_whole(self, u: Array) -> tuple[Index, Index, Array]:
        """``sample`` on the whole table's cumulative sum."""
        table = self.pairs * self.concept[:, :, None]
        table *= self.region[:, None, :]
        cum = np.cumsum(table.reshape(table.shape[0], -1), axis=1)
        mass = cum[:, -1]
        pick = np.minimum((cum < (u * mass)[:, None]).sum(axis=1), cum.shape[1] - 1)
        c, k = np.divmod(pick, table.shape[2])
        return c, k, mass


def joint_factors(state: ParticleState, obs: Encoded, total: float, cfg: SpatialConceptConfig,
                  feature_prior: Array | None = None) -> Factors:
    """The factors of the joint predictive of ``obs``, every particle at once.

    T is a product of a concept factor (CRP_C, the bags, CRP_I's denominator), a region
    factor (the Student-t; zero for a slot that is neither used nor the new one) and the
    (concept, region) counts n_Ck (gamma for a pair not seen yet): each factor is
    exponentiated on its own, scaled by its largest value. A new concept takes a new region.
    """
    rows, n_k = state.rows, state.n_k
    concept, top_c, new_c = _concept_factor(state, obs, cfg, feature_prior)
    new_k = np.argmin(n_k, axis=1)  # the first free slot: counts are whole, free ones 0
    used_k = n_k > 0
    used_k[rows, new_k] = True
    region = student_t(state, obs.x, cfg)
    top_k = region.max(axis=1)
    region -= top_k[:, None]
    np.exp(region, out=region)
    region *= used_k
    pairs = _pair_counts(state.n_ck, cfg.gamma)
    pairs[rows, new_c, :] = 0.0  # a new concept takes a new region: CRP_I's gamma / (0 + gamma)
    pairs[rows, new_c, new_k] = cfg.gamma
    return Factors(concept, pairs, region, top_c + top_k - math.log(total + cfg.alpha))


def _pair_counts(n_ck: Array, gamma: float) -> Array:
    """n_Ck, and gamma where it is 0 (counts are whole: below 1, gamma is their maximum)."""
    out: Array = np.maximum(n_ck, gamma) if gamma < 1.0 else np.where(n_ck > 0, n_ck, gamma)
    return out


def _concept_factor(state: ParticleState, obs: Encoded, cfg: SpatialConceptConfig,
                    feature_prior: Array | None) -> tuple[Array, Array, Index]:
    """CRP_C * P(bags | c) / (n_c + gamma) per concept slot, scaled by exp(-top); top; new slot.

    CRP_C is n_c / (N + alpha) for a used slot, alpha / (N + alpha) for the new one and zero
    for the rest (n_c is zero there); 1 / (N + alpha) is left to the scale.
    """
    rows, n_c = state.rows, state.n_c
    new = np.argmin(n_c, axis=1)  # the first free slot (``ensure_free``)
    crp = n_c.copy()
    crp[rows, new] = cfg.alpha
    crp /= n_c + cfg.gamma
    bags, log_scale = _bags(state, obs, cfg, feature_prior)
    top = bags.max(axis=1)
    if log_scale:
        crp *= np.exp(bags - top[:, None])
        return crp, top, new
    crp *= bags / top[:, None]
    return crp, np.log(top), new


def _bags(state: ParticleState, obs: Encoded, cfg: SpatialConceptConfig,
          feature_prior: Array | None) -> tuple[Array, bool]:
    """P_S(S | c) P_O(o | c) [P_F(f | c)] per concept slot, (R, L); True if as its logarithm.

    A bag of a few whole counts and no features is one product of rising factorials
    (``rising_predictive``); the rest is summed in log space.
    """
    factors = obs.rising_factors(state.sizes[0], state.sizes[1], cfg.beta, cfg.lambda_o)
    if (factors is not None and not obs.feature_ids.size and factors[0].size <= 2 * MAX_PRODUCT
            and min(cfg.beta, cfg.lambda_o) >= MIN_PRODUCT_PRIOR):
        return rising_predictive(state.concept, *factors, log=False), False
    if factors is not None:
        modal = rising_predictive(state.concept, *factors)
    else:
        modal = dm_predictive(state.words, obs.word_ids, obs.word_counts, cfg.beta,
                              state.word_totals)
        if obs.object_ids.size:
            modal = modal + dm_predictive(state.objects, obs.object_ids, obs.object_counts,
                                          cfg.lambda_o, state.object_totals)
    if obs.feature_ids.size:
        ids = obs.feature_ids
        prior = cfg.chi if feature_prior is None else feature_prior
        modal = modal + weighted_predictive(state.features, ids, obs.features[ids], prior,
                                            state.feature_totals)
    return modal, True


def rising_predictive(concept: Array, cols: Index, offsets: Array, log: bool = True) -> Array:
    """log prod_i (a_i + o_i) / (b_i + p_i) per concept slot, ``cols`` = the a's then the b's.

    The Dirichlet-multinomial predictive of whole counts as rising factorials, words and
    objects together: Gamma(a + n) / Gamma(a) = a (a + 1) ... (a + n - 1) for each item's
    count a and the totals b (``Encoded.rising_factors``). Each factor is at most 1; with
    ``log=False`` the product itself (for at most MAX_PRODUCT factors: no underflow).
    """
    half = cols.size // 2
    if not half:
        return np.zeros(concept.shape[:2]) if log else np.ones(concept.shape[:2])
    picked = concept[:, :, cols]
    picked += offsets
    ratio = picked[:, :, :half] / picked[:, :, half:]
    if not log:
        product: Array = ratio.prod(axis=2)
        return product
    out: Array = (np.log(ratio.prod(axis=2)) if half <= MAX_PRODUCT
                  else np.log(ratio).sum(axis=2))
    return out


def student_t(state: ParticleState, x: Array, cfg: SpatialConceptConfig) -> Array:
    """log of the NIW posterior predictive (bivariate Student-t) of x for every region slot.

    With kappa_N, m_N, S = V_N and df = nu_N - 1 per region, the scale is S f with
    f = (kappa_N + 1) / (kappa_N df), and log Gamma((df + 2) / 2) - log Gamma(df / 2) =
    log(df / 2), so the density is -log(2 pi) - log|S| / 2 - log f - (df + 2) / 2 *
    log(1 + q / (|S| f df)) with q = (x - m)^T adj(S) (x - m).
    """
    k0, (m0x, m0y) = cfg.kappa0, cfg.m0
    (v00, v01), (_, v11) = cfg.V0
    region = state.region  # n, sum x, sum y, sum xx, xy, yx, yy: basic slices are views
    n = region[..., 0]
    kappa = k0 + n
    mx = _shifted(region[..., 1], k0 * m0x) / kappa
    my = _shifted(region[..., 2], k0 * m0y) / kappa
    kmx = kappa * mx
    a = (v00 + k0 * m0x * m0x) + region[..., 3] - kmx * mx
    b = (v01 + k0 * m0x * m0y) + region[..., 4] - kmx * my
    d = (v11 + k0 * m0y * m0y) + region[..., 6] - kappa * my * my
    det = np.maximum(a * d - b * b, 1e-12)
    dx, dy = x[0] - mx, x[1] - my
    q = d * dx * dx - 2.0 * b * dx * dy + a * dy * dy
    df = (cfg.nu0 - 1.0) + n
    ratio = (kappa + 1.0) / kappa  # f * df
    out: Array = (
        -LOG_2PI - 0.5 * np.log(det) - np.log(ratio / df)
        - (0.5 * df + 1.0) * np.log1p(q / (det * ratio))
    )
    return out


def _shifted(a: Array, by: float) -> Array:
    """``by + a``, without the pass when ``by`` is 0 (the centred frame's m0)."""
    return by + a if by else a


def weighted_predictive(counts: Array, ids: Index, bag: Array, prior: float | Array,
                        totals: Array | None = None) -> Array:
    """log prod_j p_j ** f_j, p the Dirichlet posterior mean per concept slot: (R, L).

    The likelihood of a weighted (fractional) histogram, as the SpCo papers weight features.
    The Dirichlet-multinomial's Gamma ratios are a probability only for whole counts: for a
    fraction f of a class with few counts x they fall like f * digamma(x) ~ -f / x, far below
    f * log(x), which makes concepts rich in features absorb new places.
    """
    size, pseudo = _pseudo(counts, ids, prior)
    totals = counts.sum(axis=2) if totals is None else totals
    picked = counts[:, :, ids] + pseudo
    out: Array = (np.log(picked) * bag).sum(axis=2) - bag.sum() * np.log(totals + size)
    return out


def _pseudo(counts: Array, ids: Index, prior: float | Array) -> tuple[float, float | Array]:
    """The prior's total and its pseudo-counts for ``ids`` (one number if all are equal)."""
    if isinstance(prior, np.ndarray):
        return float(prior.sum()), prior[ids]
    return counts.shape[2] * prior, prior


def dm_predictive(counts: Array, ids: Index, bag: Array, prior: float | Array,
                  totals: Array | None = None) -> Array:
    """log Dirichlet-multinomial predictive of a bag (ids, counts) per concept slot: (R, L).

    ``prior``: one pseudo-count for every item, or a vector of pseudo-counts per item;
    ``totals``: the counts summed over items, if kept (else summed here).
    """
    if ids.size == 0:
        return np.zeros(counts.shape[:2])
    size, pseudo = _pseudo(counts, ids, prior)
    totals = counts.sum(axis=2) if totals is None else totals
    picked = counts[:, :, ids] + pseudo
    if ids.size <= MAX_PRODUCT and (bag == 1.0).all():
        # Gamma(a + 1) / Gamma(a) = a: products of a few terms, logged once
        rising = (totals[:, :, None] + (size + np.arange(ids.size))).prod(axis=2)
        unit: Array = np.log(picked.prod(axis=2) / rising)
        return unit
    out: Array = (
        gammaln(totals + size) - gammaln(totals + size + bag.sum())
        + (gammaln(picked + bag) - gammaln(picked)).sum(axis=2)
    )
    return out
