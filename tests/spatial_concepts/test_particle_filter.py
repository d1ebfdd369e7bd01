from __future__ import annotations

import numpy as np
import pytest

from onsite.errors import UsageError
from onsite.spatial_concepts import Observation, SpatialConceptConfig, SpatialConceptLearner
from onsite.spatial_concepts.tables import log_table

WORDS = ["kitchen", "sink", "bedroom", "bed", "here"]
OBJECTS = ["apple", "cup", "pillow"]


def _toy(n: int) -> list[Observation]:
    """Two rooms far apart with their own words and objects."""
    rng = np.random.default_rng(7)
    out = []
    for i in range(n):
        kitchen = i < n // 2
        x, y = rng.normal((0.0, 0.0) if kitchen else (6.0, 0.0), 0.6)
        words = ["kitchen", "sink"] if kitchen else ["bedroom", "bed"]
        objects = ["apple", "cup"] if kitchen else ["pillow"]
        out.append(Observation(x=x, y=y, words=words[: 1 + i % 2], objects=objects))
    return out


def _learner(**kw: object) -> SpatialConceptLearner:
    cfg = SpatialConceptConfig.model_validate({"particles": 8, "lag": 4, **kw})
    return SpatialConceptLearner(WORDS, OBJECTS, config=cfg, seed=3)


def test_same_observations_and_seed_give_identical_estimates() -> None:
    a, b, c = _learner(), _learner(), _learner()
    a.fit(_toy(40))
    b.fit(_toy(40))
    c.seed, c._rng = 4, np.random.default_rng(4)
    c.fit(_toy(40))
    ea, eb = a.estimates(), b.estimates()
    assert all(np.array_equal(getattr(ea, f), getattr(eb, f)) for f in ("pi", "phi", "W", "mean"))
    assert np.array_equal(a._state.log_weights, b._state.log_weights)
    assert not np.array_equal(a._state.log_weights, c._state.log_weights)


def test_learns_two_places() -> None:
    learner = _learner()
    learner.fit(_toy(40))
    est = learner.estimates()
    heavy = est.region_mass() > 0.2
    assert heavy.sum() == 2
    means = est.mean[heavy]
    assert sorted(np.round(means[:, 0] / 6).tolist()) == [0.0, 1.0]


def test_statistics_are_the_sums_of_the_assignments() -> None:
    learner = _learner(lag=10)
    obs = _toy(8)  # every assignment is still in the lag window
    learner.fit(obs)
    s = learner._state
    for r in range(s.n_c.shape[0]):
        cs = [int(c[r]) for _, c, _ in learner._window]
        ks = [int(k[r]) for _, _, k in learner._window]
        assert s.n_c[r].sum() == 8 and s.n_ck[r].sum() == 8
        for k in set(ks):
            xs = np.array([e.x for (e, _, kk) in learner._window if int(kk[r]) == k])
            assert s.n_k[r, k] == len(xs) and np.allclose(s.sx[r, k], xs.sum(0))
        for c in set(cs):
            words = sum(len(o.words) for o, cc in zip(obs, cs, strict=True) if cc == c)
            assert s.words[r, c].sum() == words


def test_weight_is_the_predictive_of_the_new_observation_from_its_own_table() -> None:
    learner = _learner(particles=1)
    obs = _toy(6)
    learner.fit(obs[:5])
    before = learner._state.log_weights.copy()
    enc = learner.encode(obs[5])
    learner._state.ensure_free()
    table = log_table(learner._state, enc, float(learner.steps), learner.config)
    learner.update(obs[5])
    expected = np.log(np.exp(table).sum())
    assert np.isclose(learner._state.log_weights[0] - before[0], expected)


def test_misuse() -> None:
    learner = _learner()
    with pytest.raises(UsageError, match="no observations"):
        learner.estimates()
    with pytest.raises(UsageError, match="'sofa' is not in the learner's vocabulary"):
        learner.update(Observation(x=0, y=0, words=["sofa"]))


def test_image_features_are_used() -> None:
    cfg = SpatialConceptConfig(particles=4, lag=3)
    learner = SpatialConceptLearner(WORDS, OBJECTS, config=cfg, features=2, seed=0)
    for o in _toy(10):
        learner.update(o.model_copy(update={"features": [0.9, 0.1] if o.x < 3 else [0.1, 0.9]}))
    assert learner._state.features.sum(axis=(1, 2)) == pytest.approx([10.0] * 4)
    with pytest.raises(UsageError, match="expects 2"):
        learner.update(Observation(x=0, y=0))


def test_features_are_scaled_to_their_weight_and_their_tails_dropped() -> None:
    cfg = SpatialConceptConfig(particles=2, lag=2, feature_weight=4.0, feature_floor=0.05,
                               feature_prior="empirical")
    learner = SpatialConceptLearner(WORDS, OBJECTS, config=cfg, features=3, seed=0,
                                    feature_base=[0.8, 0.1, 0.1])
    enc = learner.encode(Observation(x=0, y=0, features=[6.0, 3.0, 0.2]))
    assert enc.feature_ids.tolist() == [0, 1]
    assert enc.features.tolist() == pytest.approx([4 * 6 / 9, 4 * 3 / 9, 0.0])
    prior = learner._feature_prior
    assert prior is not None and prior.sum() == pytest.approx(cfg.feature_weight)
    assert prior[0] > prior[1] == pytest.approx(prior[2])
    with pytest.raises(UsageError, match="feature_base"):
        SpatialConceptLearner(WORDS, OBJECTS, config=cfg, features=3, feature_base=[1.0])


def test_refine_resamples_every_session_then_ends_online_learning() -> None:
    learner = _learner(sweeps=2)
    learner.fit(_toy(30))
    learner.refine()
    concepts, regions = learner.assignments()
    assert concepts.size == regions.size == 30
    assert learner._state.n_c.shape[0] == 1 and learner._state.n_c.sum() == 30
    assert np.array_equal(np.bincount(regions), learner.estimates().counts)
    with pytest.raises(UsageError, match="refined"):
        learner.update(_toy(1)[0])


SPOTS = {"hall": (0.0, 0.0), "galley": (6.0, 0.5), "lounge": (3.0, 5.0)}


def _short_teaching(seed: int, rounds: int) -> list[Observation]:
    """Three places 5-6 m apart, each named in turn ``rounds`` times, nothing else seen."""
    rng = np.random.default_rng(seed)
    return [Observation(x=x + rng.normal(0, 0.3), y=y + rng.normal(0, 0.3), utterance=f"the {name}")
            for _ in range(rounds) for name, (x, y) in SPOTS.items()]


@pytest.mark.parametrize("rounds", [2, 3])
def test_a_short_teaching_keeps_every_named_place(rounds: int) -> None:
    """The place names come from the regions the moves kept: when the last moves merged a
    region split off a place, that place's name was judged on the split and the place lost."""
    from onsite.spatial_concepts import learn

    for seed in range(8):
        places = learn("r", _short_teaching(seed, rounds), seed=seed).knowledge.places
        assert sorted(p.name for p in places) == ["galley", "hall", "lounge"], seed

