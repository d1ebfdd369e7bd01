"""Realistic logs: assignments, the adjusted Rand index, adaptive priors, scored learning."""

from __future__ import annotations

import json
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

from onsite.bench.learning import adjusted_rand_index, evaluate, read_truth, score
from onsite.errors import UsageError
from onsite.spatial_concepts import (
    Observation,
    SpatialConceptConfig,
    SpatialConceptLearner,
    learn,
    synthetic,
)
from onsite.spatial_concepts.priors import adapt


def test_adjusted_rand_index_known_values() -> None:
    assert adjusted_rand_index([0, 0, 1, 1], [0, 0, 1, 2]) == pytest.approx(0.571429, abs=1e-6)
    assert adjusted_rand_index(["a", "a", "b"], [5, 5, 7]) == 1.0
    assert adjusted_rand_index([0, 0, 0, 0], [0, 1, 2, 3]) == pytest.approx(0.0)
    assert adjusted_rand_index([0, 1, 0, 1], [0, 0, 1, 1]) < 0


def test_assignments_add_up_to_the_best_particles_statistics() -> None:
    cfg = SpatialConceptConfig(particles=6, lag=3, ess_threshold=0.9)
    words, objects = ["a", "b", "c"], ["o1", "o2"]
    learner = SpatialConceptLearner(words, objects, config=cfg, seed=1)
    rng = np.random.default_rng(0)
    for n in range(60):
        place = n % 3
        learner.update(Observation(x=6.0 * place + rng.normal(0, 0.3), y=rng.normal(0, 0.3),
                                   words=[words[place]], objects=[objects[place % 2]]))
    assert len(learner._history._parents) > 0  # resampling happened
    concepts, regions = learner.assignments()
    est = learner.estimates()
    assert concepts.size == regions.size == 60
    assert np.array_equal(np.bincount(regions, minlength=est.counts.size), est.counts)
    best = int(np.argmax(learner._state.log_weights))
    assert np.array_equal(np.bincount(concepts), learner._state.n_c[best, est.concept_slots])


def test_every_session_gets_a_concept_region_and_place() -> None:
    obs, truth = synthetic.shared_names_home(0, sessions=40)
    learned = learn("r", obs, place_words=["entrance", "kitchen", "living", "bathroom",
                                           "bedroom"], seed=0)
    names = set(learned.knowledge.place_names())
    assert len(learned.sessions) == len(obs) == len(truth.sessions)
    assert {s.place for s in learned.sessions} - {None} <= names
    data = json.loads(json.dumps(learned.to_data(), allow_nan=False))
    assert len(data["sessions"]) == 40 and data["robot"] == "r"


def test_the_position_prior_follows_the_units() -> None:
    metres, _ = synthetic.office_floor(0)
    centimetres, _ = synthetic.office_floor(0, unit=100.0)
    a, b = adapt(SpatialConceptConfig.for_logs(), metres), adapt(SpatialConceptConfig.for_logs(),
                                                                 centimetres)
    assert b.V0[0][0] == pytest.approx(1e4 * a.V0[0][0], rel=1e-3)
    assert a.kappa0 == pytest.approx(b.kappa0, rel=1e-3) and a.kappa0 < 0.01
    assert 0.2 < a.V0[0][0] < 3.0  # places of 2 to 4 m
    assert SpatialConceptConfig().position_prior == "fixed"  # the paper's homes: unchanged


def test_an_office_floor_is_learned_to_the_goals() -> None:
    obs, truth = synthetic.office_floor(0)
    (result,), _ = evaluate(obs, truth, [0])
    assert result.concept_ari >= 0.7
    assert abs(result.places - result.true_places) <= 0.25 * result.true_places


@pytest.mark.slow
@pytest.mark.parametrize("maker", ["office_floor", "building", "shared_names_home"])
def test_features_and_centimetres_do_no_harm(maker: str) -> None:
    plain, truth = getattr(synthetic, maker)(1)
    rich, _ = getattr(synthetic, maker)(1, features=365, unit=100.0)
    words = list(dict.fromkeys(t.place for t in truth.sessions))
    without = score(learn("r", plain, place_words=words, seed=1), truth)
    with_features = score(learn("r", rich, place_words=words, seed=1), truth)
    for s in (without, with_features):
        assert s.concept_ari >= 0.7 and abs(s.places - s.true_places) <= 0.25 * s.true_places
    assert with_features.places >= without.places


def test_read_truth_is_one_line_on_bad_files(tmp_path: Path) -> None:
    path = tmp_path / "truth.json"
    path.write_text('{"sessions": [{"place": "kitchen"}]}')
    with pytest.raises(UsageError, match=r"sessions\.0\.region: Field required"):
        read_truth(path)
    path.write_bytes(b"\xff")
    with pytest.raises(UsageError, match="not UTF-8"):
        read_truth(path)


def test_generated_logs_are_seeded_and_shaped_like_real_ones() -> None:
    obs, truth = synthetic.office_floor(3, features=20)
    again, _ = synthetic.office_floor(3, features=20)
    assert obs == again and len(obs) == 100
    assert len({t.region for t in truth.sessions}) == 16
    assert min(Counter(t.region for t in truth.sessions).values()) >= 2
    assert all(o.features is not None and abs(sum(o.features) - 1) < 1e-3 for o in obs)
    _, home_truth = synthetic.shared_names_home(0)
    bedrooms = {t.region for t in home_truth.sessions if t.place == "bedroom"}
    assert len(bedrooms) == 3


def test_any_script_learns_the_same_as_ascii() -> None:
    obs, _ = synthetic.shared_names_home(2, sessions=40)
    table = {w: f"場所{n}" for n, w in enumerate(sorted({w for o in obs for w in o.words}))}
    japanese = [o.model_copy(update={"words": [table[w] for w in o.words]}) for o in obs]
    names = ["entrance", "kitchen", "living", "bathroom", "bedroom"]
    a = learn("r", obs, place_words=names, seed=0)
    b = learn("r", japanese, place_words=[table[w] for w in names], seed=0)
    assert [(s.concept, s.region) for s in a.sessions] == [(s.concept, s.region) for s in b.sessions]
    assert [table[p] for p in a.knowledge.place_names()] == b.knowledge.place_names()
