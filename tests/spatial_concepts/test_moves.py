"""Split and merge moves: the collapsed posterior they score, and what they change."""

from __future__ import annotations

import numpy as np
import pytest

from onsite.spatial_concepts import Observation, SpatialConceptConfig, SpatialConceptLearner
from onsite.spatial_concepts.moves import improve, two_means
from onsite.spatial_concepts.posterior import (
    Posterior,
    Sessions,
    dm_log_marginal,
    niw_log_marginal,
    prequential_features,
)
from onsite.spatial_concepts.priors import adapt, place_scale
from onsite.spatial_concepts.state import ParticleState
from onsite.spatial_concepts.tables import dm_predictive, student_t, weighted_predictive
from onsite.spatial_concepts.vocabularies import Encoded

WORDS = ["kitchen", "bedroom", "here"]
OBJECTS = ["cup", "pillow"]
CFG = SpatialConceptConfig.for_logs(alpha=2.0, kappa0=0.01, V0=((0.5, 0.1), (0.1, 0.7)),
                                    m0=(0.2, -0.1))


def _encoded(rng: np.random.Generator, n: int, features: int = 0) -> list[Encoded]:
    """Random sessions: a position, one or two words, an object, maybe a feature histogram."""
    out = []
    for _ in range(n):
        words = np.unique(rng.integers(0, len(WORDS), 2))
        f = rng.dirichlet(np.ones(features)) if features else np.zeros(0)
        out.append(Encoded(rng.normal(0, 2, 2), words, np.ones(words.size),
                           np.array([int(rng.integers(0, 2))]), np.ones(1), f,
                           np.arange(features)))
    return out


def test_each_term_is_the_product_of_the_gibbs_tables_factors() -> None:
    rng = np.random.default_rng(0)
    sessions = _encoded(rng, 9, features=5)
    prior = np.array([0.1, 0.3, 0.2, 0.2, 0.2])
    state = ParticleState.empty(1, len(WORDS), len(OBJECTS), 5)
    position = words = objects = features = 0.0
    zero = np.zeros(1, dtype=np.intp)
    for enc in sessions:
        position += student_t(state, enc.x, CFG)[0, 0]
        words += dm_predictive(state.words, enc.word_ids, enc.word_counts, CFG.beta)[0, 0]
        objects += dm_predictive(state.objects, enc.object_ids, enc.object_counts,
                                 CFG.lambda_o)[0, 0]
        features += weighted_predictive(state.features, enc.feature_ids, enc.features, prior)[0, 0]
        state.add(zero, zero, enc)
    stacked = Sessions.stack(sessions, len(WORDS), len(OBJECTS), 5)
    assert niw_log_marginal(stacked.x, CFG) == pytest.approx(position, rel=1e-9)
    everyone = np.arange(len(sessions))
    assert dm_log_marginal(stacked.words.total(everyone), CFG.beta) == pytest.approx(words)
    assert dm_log_marginal(stacked.objects.total(everyone), CFG.lambda_o) == pytest.approx(
        objects)
    assert prequential_features(stacked.features, everyone, prior) == pytest.approx(features)
    later = everyone[3:]  # a group's terms use only its own sessions
    assert stacked.words.total(later).sum() == sum(e.word_counts.sum() for e in sessions[3:])


def _two_rooms(n: int) -> tuple[Posterior, np.ndarray]:
    """Two rooms 8 m apart with their own words and objects; labels: room of each session."""
    rng = np.random.default_rng(1)
    room = np.arange(n) % 2
    sessions = [Encoded(np.array([8.0 * r, 0.0]) + rng.normal(0, 0.6, 2), np.array([r]),
                        np.ones(1), np.array([r]), np.ones(1), np.zeros(0)) for r in room]
    return Posterior(Sessions.stack(sessions, len(WORDS), len(OBJECTS), 0), CFG), room


def test_a_concept_and_region_holding_two_rooms_is_split() -> None:
    post, room = _two_rooms(16)
    merged = np.zeros(16, dtype=np.intp)
    c, k = improve(post, merged, merged, limit=10)
    assert np.array_equal(c, room) and np.array_equal(k, room)
    assert post.total(c, k) > post.total(merged, merged)


def test_one_room_split_in_two_concepts_and_regions_is_merged() -> None:
    post, room = _two_rooms(16)
    split = np.where(np.arange(16) < 8, room, room + 2)  # each room in two halves
    c, k = improve(post, split, split, limit=10)
    assert np.array_equal(c, room) and np.array_equal(k, room)


def test_a_search_never_lowers_the_posterior() -> None:
    rng = np.random.default_rng(2)
    sessions = _encoded(rng, 30, features=4)
    post = Posterior(Sessions.stack(sessions, len(WORDS), len(OBJECTS), 4), CFG)
    c0, k0 = rng.integers(0, 4, 30), rng.integers(0, 5, 30)
    before = post.total(c0, k0)
    c, k = improve(post, c0, k0, limit=30)
    assert post.total(c, k) >= before
    assert set(c.tolist()) == set(range(c.max() + 1))  # dense labels


def test_two_means_separates_two_clusters() -> None:
    rng = np.random.default_rng(3)
    x = np.vstack([rng.normal(0, 0.5, (6, 2)), rng.normal(5, 0.5, (4, 2))])
    side = two_means(x)
    assert len(set(side[:6].tolist())) == 1 and len(set(side[6:].tolist())) == 1
    assert side[0] != side[-1]


def test_refine_with_moves_keeps_statistics_and_labels_together() -> None:
    rng = np.random.default_rng(4)
    learner = SpatialConceptLearner(WORDS, OBJECTS, seed=0, config=SpatialConceptConfig.for_logs(
        particles=4, lag=3, kappa0=0.05))
    for n in range(40):
        r = n % 2
        learner.update(Observation(x=8.0 * r + rng.normal(0, 0.6), y=rng.normal(0, 0.6),
                                   words=[WORDS[r], "here"], objects=[OBJECTS[r]]))
    learner.refine()
    concepts, regions = learner.assignments()
    est = learner.estimates()
    assert np.array_equal(np.bincount(regions, minlength=est.counts.size), est.counts)
    assert np.array_equal(concepts, np.arange(40) % 2) or np.array_equal(
        concepts, 1 - np.arange(40) % 2)


def test_moves_are_for_logs_only() -> None:
    assert SpatialConceptConfig().split_merge is False  # the built-in homes: unchanged
    assert SpatialConceptConfig.for_logs().split_merge is True


def test_filler_words_heard_everywhere_do_not_widen_the_place_scale() -> None:
    rng = np.random.default_rng(5)
    obs = []
    for n in range(60):
        place = n % 4  # four places of about 1 m spread, 20 m apart
        x, y = rng.normal((20.0 * (place % 2), 20.0 * (place // 2)), 1.0)
        fillers = [f"filler{int(i)}" for i in rng.choice(12, 3, replace=False)]
        obs.append(Observation(x=x, y=y, words=[f"place{place}", *fillers]))
    xy = np.array([(o.x, o.y) for o in obs])
    scale = place_scale(obs, xy)
    assert scale is not None and 0.7 < scale < 1.5  # twelve fillers, four place names
    assert adapt(SpatialConceptConfig.for_logs(), obs).V0[0][0] == pytest.approx(
        1.5 * scale**2, rel=1e-4)
