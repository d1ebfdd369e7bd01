"""Reading the model's parameters off one particle, and the two tables the planner needs."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from onsite.spatial_concepts.arrays import Array, Index
from onsite.spatial_concepts.config import SpatialConceptConfig
from onsite.spatial_concepts.state import ParticleState


@dataclass(frozen=True)
class Estimates:
    """pi, phi, W, xi (and detection rates), region Gaussians of the best particle.

    Indices are dense over the particle's used concepts (L) and regions (K); positions are
    in world coordinates (the learner's centring is undone).
    """

    pi: Array  # (L,) concept weights
    phi: Array  # (L, K) region distribution of each concept
    W: Array  # (L, G) place-word distribution of each concept
    xi: Array  # (L, D) object-label distribution of each concept (per object token)
    rate: Array  # (L, D) expected detections of each object per session of the concept
    mean: Array  # (K, 2) region means mu_k
    covariance: Array  # (K, 2, 2) region covariances Sigma_k
    counts: Array  # (K,) observations per region
    concept_slots: Index  # (L,) the particle's slot of each concept (sorted)
    region_slots: Index  # (K,) the particle's slot of each region (sorted)
    object_table: str = "rate"

    def region_mass(self) -> Array:
        """P(i) = sum_C pi_C phi_C[i]."""
        out: Array = self.pi @ self.phi
        return out

    def words_given_region(self) -> Array:
        """P(w | i): the joint J[w, i] = sum_C W_C[w] phi_C[i] pi_C normalised over w."""
        joint = np.einsum("cw,ci,c->wi", self.W, self.phi, self.pi)
        out: Array = joint / joint.sum(axis=0, keepdims=True)
        return out

    def regions_given_object(self) -> Array:
        """P(i | o) = sum_C phi_C[i] xi_C[o] pi_C normalised over i: shape (D, K)."""
        xi = self.rate if self.object_table == "rate" else self.xi
        joint = np.einsum("ci,co,c->oi", self.phi, xi, self.pi)
        out: Array = joint / joint.sum(axis=1, keepdims=True)
        return out

    def object_marginal(self) -> Array:
        """P(a session in this area reports o at least once): sum_C pi_C (1 - exp(-rate_C[o]))."""
        out: Array = self.pi @ (1.0 - np.exp(-self.rate))
        return out


def read_estimates(
    state: ParticleState, best: int, steps: int, cfg: SpatialConceptConfig, origin: Array
) -> Estimates:
    """The spec's point estimates from particle ``best`` (never averaged across particles)."""
    used_c = np.flatnonzero(state.n_c[best] > 0)
    used_k = np.flatnonzero(state.n_k[best] > 0)
    n_c = state.n_c[best, used_c]
    n_ck = state.n_ck[best][np.ix_(used_c, used_k)]
    big_l, big_k = used_c.size, used_k.size
    pi = (n_c + cfg.alpha / big_l) / (steps + cfg.alpha)
    phi = (n_ck + cfg.gamma / big_k) / (n_c + cfg.gamma)[:, None]
    words, objects = state.words[best, used_c], state.objects[best, used_c]
    w = (words + cfg.beta) / (words.sum(axis=1, keepdims=True) + words.shape[1] * cfg.beta)
    size = objects.shape[1] * cfg.lambda_o
    xi = (objects + cfg.lambda_o) / (objects.sum(axis=1, keepdims=True) + size)
    rate = (objects + cfg.lambda_o) / (n_c + 1.0)[:, None]
    mean, cov = _gaussians(state, best, used_k, cfg)
    return Estimates(pi=pi, phi=phi, W=w, xi=xi, rate=rate, mean=mean + origin, covariance=cov,
                     counts=state.n_k[best, used_k], concept_slots=used_c, region_slots=used_k,
                     object_table=cfg.object_table)


def _gaussians(
    state: ParticleState, best: int, used_k: Index, cfg: SpatialConceptConfig
) -> tuple[Array, Array]:
    """mu_k = m_N and Sigma_k = V_N / (nu_N - d - 1) of the used regions (centred frame)."""
    m0, v0 = np.asarray(cfg.m0), np.asarray(cfg.V0)
    n = state.n_k[best, used_k]
    kappa = cfg.kappa0 + n
    mean = (cfg.kappa0 * m0 + state.sx[best, used_k]) / kappa[:, None]
    v_n = v0 + state.sxx[best, used_k] + cfg.kappa0 * np.outer(m0, m0)
    v_n = v_n - kappa[:, None, None] * np.einsum("ki,kj->kij", mean, mean)
    v_n = 0.5 * (v_n + np.swapaxes(v_n, 1, 2))
    dof = np.maximum(cfg.nu0 + n - 3.0, 1e-6)
    return mean, v_n / dof[:, None, None]
