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


def log_table(state: ParticleState, obs: Encoded, total: float, cfg: SpatialConceptConfig,
              feature_prior: Array | None = None) -> Array:
    """The (R, L, K) log joint predictive of ``obs`` under each particle's statistics.

    ``feature_prior``: Dirichlet pseudo-counts per feature class (default ``chi`` each).
    """
    crp_c, new_c = _crp_concepts(state.n_c, total, cfg.alpha)
    crp_i = _crp_regions(state, new_c, cfg.gamma)
    position = student_t(state, obs.x, cfg)
    modal = dm_predictive(state.words, obs.word_ids, obs.word_counts, cfg.beta)
    modal += dm_predictive(state.objects, obs.object_ids, obs.object_counts, cfg.lambda_o)
    if obs.feature_ids.size:
        ids = obs.feature_ids
        prior = cfg.chi if feature_prior is None else feature_prior
        modal += weighted_predictive(state.features, ids, obs.features[ids], prior)
    out: Array = (crp_c + modal)[:, :, None] + crp_i + position[:, None, :]
    return out


def _first_free(used: Mask) -> Index:
    """Each particle's first unused slot (there is always one: see ``ensure_free``)."""
    out: Index = np.argmin(used, axis=1)
    return out


def _crp_concepts(n_c: Array, total: float, alpha: float) -> tuple[Array, Index]:
    """log CRP_C over slots: n_c / (N + alpha) if used, alpha / (N + alpha) for the new one."""
    used = n_c > 0
    new = _first_free(used)
    out = np.where(used, np.log(np.where(used, n_c, 1.0)), NEG)
    out[np.arange(n_c.shape[0]), new] = np.log(alpha)
    return out - np.log(total + alpha), new


def _crp_regions(state: ParticleState, new_c: Index, gamma: float) -> Array:
    """log CRP_I(k | c): n_ck, or gamma for a region c has not used yet or the new region."""
    n_ck, n_c = state.n_ck, state.n_c
    used_k = state.n_k > 0
    new_k = _first_free(used_k)
    rows = np.arange(n_c.shape[0])
    allowed = used_k.copy()
    allowed[rows, new_k] = True
    counts = np.where(n_ck > 0, n_ck, gamma)
    out = np.where(allowed[:, None, :], np.log(counts), NEG)
    out -= np.log(n_c + gamma)[:, :, None]
    out[rows, new_c, :] = NEG
    out[rows, new_c, new_k] = 0.0
    return out


def student_t(state: ParticleState, x: Array, cfg: SpatialConceptConfig) -> Array:
    """log of the NIW posterior predictive (bivariate Student-t) of x for every region slot."""
    (v00, v01), (_, v11) = cfg.V0
    m0x, m0y = cfg.m0
    k0, n = cfg.kappa0, state.n_k
    kappa = k0 + n
    mx = (k0 * m0x + state.sx[..., 0]) / kappa
    my = (k0 * m0y + state.sx[..., 1]) / kappa
    sxx = state.sxx
    a = v00 + sxx[..., 0, 0] + k0 * m0x * m0x - kappa * mx * mx
    b = v01 + sxx[..., 0, 1] + k0 * m0x * m0y - kappa * mx * my
    d = v11 + sxx[..., 1, 1] + k0 * m0y * m0y - kappa * my * my
    df = cfg.nu0 + n - 1.0
    f = (kappa + 1.0) / (kappa * df)
    det = np.maximum(a * d - b * b, 1e-12) * f * f
    dx, dy = x[0] - mx, x[1] - my
    maha = (d * dx * dx - 2.0 * b * dx * dy + a * dy * dy) * f / det
    out: Array = (
        _log_gamma_ratio(df) - np.log(df * np.pi)
        - 0.5 * np.log(det) - (df + 2.0) / 2.0 * np.log1p(maha / df)
    )
    return out


def _log_gamma_ratio(df: Array) -> Array:
    """log Gamma((df + 2) / 2) - log Gamma(df / 2) = log(df / 2), exactly (d = 2)."""
    out: Array = np.log(df / 2.0)
    return out


def weighted_predictive(counts: Array, ids: Index, bag: Array, prior: float | Array) -> Array:
    """log prod_j p_j ** f_j, p the Dirichlet posterior mean per concept slot: (R, L).

    The likelihood of a weighted (fractional) histogram, as the SpCo papers weight features.
    The Dirichlet-multinomial's Gamma ratios are a probability only for whole counts: for a
    fraction f of a class with few counts x they fall like f * digamma(x) ~ -f / x, far below
    f * log(x), which makes concepts rich in features absorb new places.
    """
    size, pseudo = _pseudo(counts, ids, prior)
    totals = counts.sum(axis=2)
    picked = counts[:, :, ids] + pseudo
    out: Array = (np.log(picked) * bag).sum(axis=2) - bag.sum() * np.log(totals + size)
    return out


def _pseudo(counts: Array, ids: Index, prior: float | Array) -> tuple[float, Array]:
    """The prior's total and its pseudo-counts for ``ids``."""
    if isinstance(prior, np.ndarray):
        return float(prior.sum()), prior[ids]
    return counts.shape[2] * prior, np.full(ids.size, prior)


def dm_predictive(counts: Array, ids: Index, bag: Array, prior: float | Array) -> Array:
    """log Dirichlet-multinomial predictive of a bag (ids, counts) per concept slot: (R, L).

    ``prior``: one pseudo-count for every item, or a vector of pseudo-counts per item.
    """
    if ids.size == 0:
        return np.zeros(counts.shape[:2])
    size, pseudo = _pseudo(counts, ids, prior)
    totals = counts.sum(axis=2)
    picked = counts[:, :, ids] + pseudo
    out: Array = (
        gammaln(totals + size) - gammaln(totals + size + bag.sum())
        + (gammaln(picked + bag) - gammaln(picked)).sum(axis=2)
    )
    return out
