from __future__ import annotations

import numpy as np
from scipy.special import gammaln
from scipy.stats import multivariate_t

from onsite.spatial_concepts import SpatialConceptConfig
from onsite.spatial_concepts.state import ParticleState
from onsite.spatial_concepts.tables import (
    FLAT_TABLE,
    Factors,
    dm_predictive,
    joint_table,
    log_table,
    rising_predictive,
    student_t,
    weighted_predictive,
)
from onsite.spatial_concepts.vocabularies import Encoded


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


def test_rising_factorials_are_the_dirichlet_multinomial_predictives() -> None:
    """Words said twice and objects, scored as one product, equal the two Gamma forms."""
    cfg = SpatialConceptConfig(beta=0.3, lambda_o=0.2)
    state = ParticleState.empty(2, vocab=4, objects=3, features=0)
    rng = np.random.default_rng(0)
    for _ in range(12):
        w, o = rng.integers(0, 4, size=3), rng.integers(0, 3, size=2)
        seen = Encoded(rng.normal(size=2), np.unique(w), np.bincount(w)[np.unique(w)].astype(np.float64),
                       np.unique(o), np.bincount(o)[np.unique(o)].astype(np.float64), np.zeros(0))
        state.add(rng.integers(0, 3, size=2), np.zeros(2, dtype=np.intp), seen)
    obs = Encoded(np.zeros(2), np.array([0, 2]), np.array([2.0, 1.0]), np.array([1]),
                  np.array([3.0]), np.zeros(0))
    factors = obs.rising_factors(4, 3, cfg.beta, cfg.lambda_o)
    assert factors is not None
    got = rising_predictive(state.concept, *factors)
    want = (dm_predictive(state.words, obs.word_ids, obs.word_counts, cfg.beta)
            + dm_predictive(state.objects, obs.object_ids, obs.object_counts, cfg.lambda_o))
    assert np.allclose(got, want)
    assert np.allclose(rising_predictive(state.concept, *factors, log=False), np.exp(want))
    halves = Encoded(np.zeros(2), np.array([0]), np.array([0.5]), np.array([1]),
                     np.ones(1), np.zeros(0))
    assert halves.rising_factors(4, 3, cfg.beta, cfg.lambda_o) is None  # Gamma functions


def test_the_joint_table_is_the_product_of_the_specs_terms() -> None:
    """log T = log CRP_C + log CRP_I + log t_k + log P_S + log P_O, term by term."""
    cfg = SpatialConceptConfig()
    state = _state_with([(0.0, 0.0), (0.1, 0.2), (2.0, 2.0)])  # concept 0, region 0
    obs = _encoded(0.0, 0.1)
    table, scale = joint_table(state, obs, total=3.0, cfg=cfg)
    got = log_table(state, obs, total=3.0, cfg=cfg)[0]
    assert np.allclose(np.exp(got), table[0] * np.exp(scale[0]))
    position = student_t(state, obs.x, cfg)[0]
    bags = (dm_predictive(state.words, obs.word_ids, obs.word_counts, cfg.beta)
            + dm_predictive(state.objects, obs.object_ids, obs.object_counts, cfg.lambda_o))[0]
    old = np.log(3 / (3 + cfg.alpha)) + bags[0]
    assert np.isclose(got[0, 0], old + np.log(3 / (3 + cfg.gamma)) + position[0])
    assert np.isclose(got[0, 1], old + np.log(cfg.gamma / (3 + cfg.gamma)) + position[1])
    new = np.log(cfg.alpha / (3 + cfg.alpha)) + bags[1]
    assert np.isclose(got[1, 1], new + position[1])  # a new concept takes a new region
    assert (table[0, 1, [0, 2, 3]] == 0).all() and (table[0, 2:] == 0).all()


def test_a_large_table_samples_the_cell_its_cumulative_sum_gives() -> None:
    """Drawn by row sums and then within the row, a large table gives the cell the whole
    table's cumulative sum gives for the same uniform numbers, and the same mass."""
    rng = np.random.default_rng(0)
    pairs = rng.random((5, 16, 16)) * (rng.random((5, 16, 16)) > 0.3)
    factors = Factors(rng.random((5, 16)), pairs, rng.random((5, 16)) * (rng.random((5, 16)) > 0.2),
                      np.zeros(5))
    assert FLAT_TABLE < 16 * 16
    whole = factors.pairs * factors.concept[:, :, None] * factors.region[:, None, :]
    cum = np.cumsum(whole.reshape(5, -1), axis=1)
    for _ in range(50):
        u = rng.random(5)
        c, k, mass = factors.sample(u)
        pick = (cum < (u * cum[:, -1])[:, None]).sum(axis=1)
        assert np.array_equal(c * 16 + k, pick) and np.allclose(mass, cum[:, -1])
        assert (whole[np.arange(5), c, k] > 0).all()


def test_a_particle_built_from_labels_is_the_one_built_session_by_session() -> None:
    rng = np.random.default_rng(1)
    encoded = [Encoded(rng.normal(size=2), np.array([int(rng.integers(3))]), np.ones(1),
                       np.array([0, 1]), np.array([1.0, 2.0]), np.zeros(0)) for _ in range(40)]
    concepts, regions = rng.integers(0, 5, 40), rng.integers(0, 7, 40)
    built = ParticleState.from_labels(concepts, regions, encoded, (3, 2, 0))
    one_by_one = ParticleState.empty(1, 3, 2, 0)
    one_by_one._grow(int(concepts.max()) - 2, int(regions.max()) - 2)
    for t, enc in enumerate(encoded):
        one_by_one.add(concepts[t:t + 1], regions[t:t + 1], enc)
    for got, want in ((built.concept, one_by_one.concept), (built.n_ck, one_by_one.n_ck),
                      (built.region, one_by_one.region)):
        assert np.array_equal(got, want)  # the same sums, to the bit
