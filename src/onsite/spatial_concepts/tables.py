"""The joint table log T[r, c, k] of one observation, for all particles at once (log space).

log T = log CRP_C(c) + log CRP_I(k | c) + log t_k(x) + log P_S(S | c) + log P_O(o | c)
        [+ log P_F(f | c)], over used slots plus each particle's first free ("new") slot.
"""

from __future__ import annotations

import numpy as np
from scipy.special import gammaln

from onsite.spatial_concepts.config import SpatialConceptConfig
from onsite.spatial_concepts.state import Array, Encoded, Index, Mask, ParticleState

NEG = -np.inf
MAX_PRODUCT = 16  # items of a bag of ones whose predictive is one product (no overflow)


def log_table(state: ParticleState, obs: Encoded, total: float, cfg: SpatialConceptConfig,
              feature_prior: Array | None = None) -> Array:
    """The (R, L, K) log joint predictive of ``obs`` under each particle's statistics.

    ``feature_prior``: Dirichlet pseudo-counts per feature class (default ``chi`` each).
    The terms of a concept (CRP_C, the bags, CRP_I's denominator) and of a region (the
    Student-t, or -inf for a slot that is neither used nor the new one) are added to the
    (concept, region) counts once each.
    """
    rows, n_c = state.rows, state.n_c
    concept, new_c = _crp_concepts(n_c, total, cfg.alpha, rows)
    concept += _bags(state, obs, cfg, feature_prior)
    used_k = state.n_k > 0
    new_k = _first_free(used_k)
    used_k[rows, new_k] = True
    position = student_t(state, obs.x, cfg)
    out: Array = np.log(np.where(state.n_ck > 0, state.n_ck, cfg.gamma))
    out += (concept - np.log(n_c + cfg.gamma))[:, :, None]
    out += np.where(used_k, position, NEG)[:, None, :]
    out[rows, new_c, :] = NEG  # a new concept takes a new region
    out[rows, new_c, new_k] = concept[rows, new_c] + position[rows, new_k]
    return out


def _bags(state: ParticleState, obs: Encoded, cfg: SpatialConceptConfig,
          feature_prior: Array | None) -> Array:
    """log P_S(S | c) + log P_O(o | c) [+ log P_F(f | c)] per concept slot: (R, L)."""
    modal = dm_predictive(state.words, obs.word_ids, obs.word_counts, cfg.beta, state.word_totals)
    if obs.object_ids.size:
        modal = modal + dm_predictive(state.objects, obs.object_ids, obs.object_counts,
                                      cfg.lambda_o, state.object_totals)
    if obs.feature_ids.size:
        ids = obs.feature_ids
        prior = cfg.chi if feature_prior is None else feature_prior
        modal = modal + weighted_predictive(state.features, ids, obs.features[ids], prior,
                                            state.feature_totals)
    return modal


def _first_free(used: Mask) -> Index:
    """Each particle's first unused slot (there is always one: see ``ensure_free``)."""
    out: Index = np.argmin(used, axis=1)
    return out


def _crp_concepts(n_c: Array, total: float, alpha: float, rows: Index) -> tuple[Array, Index]:
    """log CRP_C over slots: n_c / (N + alpha) if used, alpha / (N + alpha) for the new one."""
    used = n_c > 0
    new = _first_free(used)
    out = np.log(n_c, out=np.full(n_c.shape, NEG), where=used)
    out[rows, new] = np.log(alpha)
    out -= np.log(total + alpha)
    return out, new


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
    mx = (k0 * m0x + region[..., 1]) / kappa
    my = (k0 * m0y + region[..., 2]) / kappa
    a = (v00 + k0 * m0x * m0x) + region[..., 3] - kappa * mx * mx
    b = (v01 + k0 * m0x * m0y) + region[..., 4] - kappa * mx * my
    d = (v11 + k0 * m0y * m0y) + region[..., 6] - kappa * my * my
    det = np.maximum(a * d - b * b, 1e-12)
    dx, dy = x[0] - mx, x[1] - my
    q = d * dx * dx - 2.0 * b * dx * dy + a * dy * dy
    df = (cfg.nu0 - 1.0) + n
    ratio = (kappa + 1.0) / kappa  # f * df
    out: Array = (
        -np.log(2.0 * np.pi) - 0.5 * np.log(det) - np.log(ratio / df)
        - (0.5 * df + 1.0) * np.log1p(q / (det * ratio))
    )
    return out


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
