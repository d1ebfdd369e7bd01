from __future__ import annotations

import numpy as np
from scipy.special import gammaln
from scipy.stats import multivariate_t

from onsite.spatial_concepts import SpatialConceptConfig
from onsite.spatial_concepts.state import Encoded, ParticleState
from onsite.spatial_concepts.tables import (
    dm_predictive,
    log_table,
    student_t,
    weighted_predictive,
)


def _encoded(x: float, y: float) -> Encoded:
    ids = np.array([0], dtype=np.intp)
    return Encoded(np.array([x, y]), ids, np.ones(1), ids, np.ones(1), np.zeros(0))


def _state_with(points: list[tuple[float, float]]) -> ParticleState:
    state = ParticleState.empty(1, vocab=3, objects=2, features=0)
    zero = np.zeros(1, dtype=np.intp)
    for x, y in points:
        state.add(zero, zero, _encoded(x, y))
    return state


def test_student_t_is_the_niw_posterior_predictive() -> None:
    cfg = SpatialConceptConfig(m0=(0.5, -0.5), kappa0=2.0, V0=((2.0, 0.3), (0.3, 1.0)), nu0=4.0)
    pts = np.array([(1.0, 2.0), (1.5, 1.0), (0.2, 0.7), (2.0, 2.2)])
    state = _state_with([tuple(p) for p in pts])
    m0, v0, n = np.array(cfg.m0), np.array(cfg.V0), len(pts)
    kappa, nu = cfg.kappa0 + n, cfg.nu0 + n
    mean = (cfg.kappa0 * m0 + pts.sum(0)) / kappa
    v_n = v0 + pts.T @ pts + cfg.kappa0 * np.outer(m0, m0) - kappa * np.outer(mean, mean)
    df = nu - 1
    expected = multivariate_t(loc=mean, shape=v_n * (kappa + 1) / (kappa * df), df=df)
    x = np.array([0.3, 1.9])
    got = student_t(state, x, cfg)
    assert np.isclose(got[0, 0], expected.logpdf(x))
    prior = multivariate_t(loc=m0, shape=v0 * (cfg.kappa0 + 1) / (cfg.kappa0 * (cfg.nu0 - 1)),
                           df=cfg.nu0 - 1)
    assert np.isclose(got[0, 1], prior.logpdf(x))  # an empty slot is the prior predictive


def test_dirichlet_multinomial_predictive() -> None:
    counts = np.array([[[3.0, 0.0, 1.0], [0.0, 0.0, 0.0]]])
    ids, bag, beta = np.array([0, 2], dtype=np.intp), np.array([2.0, 1.0]), 0.1
    got = dm_predictive(counts, ids, bag, beta)
    for c in range(2):
        a = counts[0, c] + beta
        full = np.zeros(3)
        full[ids] = bag
        want = gammaln(a.sum()) - gammaln(a.sum() + 3) + np.sum(gammaln(a + full) - gammaln(a))
        assert np.isclose(got[0, c], want)


def test_weighted_features_are_a_tempered_multinomial() -> None:
    # concept 0 has seen a lot of class 0, concept 1 nothing; one session's histogram
    counts = np.array([[[9.0, 0.5, 0.5], [0.0, 0.0, 0.0]]])
    ids, bag, chi = np.array([1, 2], dtype=np.intp), np.array([0.6, 0.4]), 0.01
    got = weighted_predictive(counts, ids, bag, chi)
    for c in range(2):
        p = (counts[0, c] + chi) / (counts[0, c].sum() + 3 * chi)
        assert np.isclose(got[0, c], 0.6 * np.log(p[1]) + 0.4 * np.log(p[2]))
    one_hot = weighted_predictive(counts, np.array([1], dtype=np.intp), np.ones(1), chi)
    whole = dm_predictive(counts, np.array([1], dtype=np.intp), np.ones(1), chi)
    assert np.allclose(one_hot, whole)  # one whole count: the Dirichlet-multinomial
    # a histogram unlike concept 0's prefers the empty concept (the Gamma ratios did not)
    assert got[0, 1] > got[0, 0]
    assert dm_predictive(counts, ids, bag, chi)[0, 1] < dm_predictive(counts, ids, bag, chi)[0, 0]


def test_a_new_concept_takes_a_new_region() -> None:
    cfg = SpatialConceptConfig()
    state = _state_with([(0.0, 0.0), (0.1, 0.2)])
    table = log_table(state, _encoded(0.0, 0.1), total=2.0, cfg=cfg)
    assert np.isfinite(table[0, 0, :2]).all()  # existing concept: its region or a new one
    assert np.isfinite(table[0, 1]).tolist() == [False, True, False, False]
    assert not np.isfinite(table[0, 2:]).any()
