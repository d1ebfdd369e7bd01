"""Words that say where: informative weights, place names, synonyms, sentences, the real log."""

from __future__ import annotations

import json
from collections import Counter
from pathlib import Path

import numpy as np
import pytest

from onsite.bench.learning import evaluate, read_truth, score
from onsite.spatial_concepts import (
    SpatialConceptConfig,
    learn,
    read_observations,
    synthetic,
)
from onsite.spatial_concepts.informative import local_words, weights_from_counts
from onsite.spatial_concepts.observations import Observation, segmented
from onsite.spatial_concepts.segment import segment, segment_all

SPCO = Path(__file__).parents[1] / "fixtures" / "spco"


def _toy_counts() -> tuple[np.ndarray, np.ndarray]:
    """Four equal regions of 10 sessions: a name of one, a name of two, a filler of all."""
    sessions = np.full(4, 10.0)
    counts = np.array([[10.0, 0, 0, 0],  # name of region 0
                       [0, 10.0, 10.0, 0],  # one name for two regions
                       [5.0, 5.0, 5.0, 5.0],  # filler said everywhere
                       [3.0, 2.0, 2.0, 3.0]])  # filler, unevenly
    return counts, sessions


def test_weights_order_names_over_shared_names_over_fillers() -> None:
    w = weights_from_counts(*_toy_counts())
    assert w[0] > w[1] > 0.3 > 0.05 > w[3] and w[2] == pytest.approx(0.0, abs=1e-9)
    assert w[0] > 0.7  # one pseudo occurrence of 11 spread over the regions


def test_one_region_keeps_every_word_a_place_name() -> None:
    counts = np.array([[4.0], [9.0]])
    assert weights_from_counts(counts, np.array([9.0])).tolist() == [1.0, 1.0]
    assert local_words(counts, np.array([9.0])).all()


def _entropy(sessions: np.ndarray) -> float:
    p = sessions / sessions.sum()
    return float(-(p * np.log(p)).sum())


def test_information_does_not_change_when_a_place_is_cut_into_two_regions() -> None:
    """I_w = weight * H(K): the same for a name whether its place is one region or two."""
    whole_n, cut_n = np.array([10.0, 10.0]), np.array([5.0, 5.0, 10.0])
    whole = weights_from_counts(np.array([[10.0, 0.0], [5.0, 5.0]]), whole_n)
    cut = weights_from_counts(np.array([[5.0, 5.0, 0.0], [2.5, 2.5, 5.0]]), cut_n)
    assert cut[0] * _entropy(cut_n) == pytest.approx(whole[0] * _entropy(whole_n), abs=0.02)
    assert cut[1] == pytest.approx(0.0, abs=1e-9) and whole[1] == pytest.approx(0.0, abs=1e-9)


def test_local_words_are_the_names_not_the_fillers() -> None:
    assert local_words(*_toy_counts()).tolist() == [True, True, False, False]


def test_a_name_said_only_in_its_regions_is_local_however_few_their_sessions() -> None:
    """Three sessions of a name, its place cut into regions of two and one that hold nothing
    else: local (the test on occurrences called it a filler, said as often as the regions are
    visited); a word said in every session is not, a word said once in a large region is."""
    sessions = np.array([2.0, 1, 3, 3])
    said = np.array([[2.0, 1, 0, 0], [2, 1, 3, 3], [0, 0, 1, 0]])
    assert local_words(said, sessions).tolist() == [True, False, True]


def test_segmentation_of_spaced_english_and_unsegmented_japanese() -> None:
    assert segment("ここ が げんかん") == ["ここ", "が", "げんかん"]
    assert segment("This is the Kitchen!") == ["This", "is", "the", "Kitchen"]  # as a log's words
    assert segment("きょういんべや") == ["きょういんべや"]  # kana only: the dictionary would cut it
    pytest.importorskip("janome")
    assert segment("ここが台所です。") == ["ここ", "が", "台所", "です"]
    assert segment("ここは会議室です") == ["ここ", "は", "会議室", "です"]  # a compound noun whole
    assert segment("会議室") == ["会議室"]


def test_words_a_log_separates_already_are_never_cut_again() -> None:
    """A log whose utterances separate their words (a bag's words topic) keeps a one-word
    utterance whole; a kana with a combining sound mark is one letter (NFC)."""
    import unicodedata

    spaced = segment_all(["ここ が かいぎしつ", "かいぎしつ",
                          unicodedata.normalize("NFD", "きょういんべや は ここ")])
    assert spaced == [["ここ", "が", "かいぎしつ"], ["かいぎしつ"], ["きょういんべや", "は", "ここ"]]
    assert segment(unicodedata.normalize("NFD", "ここ で べや")) == ["ここ", "で", "べや"]


def test_a_bag_and_a_log_of_one_teaching_give_the_same_words() -> None:
    """A session's words in a log, or the same words joined by spaces in an utterance (as a bag
    records them), are the same words once the log is segmented."""
    logged = [Observation(x=0.0, y=0.0, words=w) for w in (["ここ", "が", "かいぎしつ"],
                                                          ["かいぎしつ"])]
    bagged = [Observation(x=0.0, y=0.0, utterance=" ".join(o.words)) for o in logged]
    assert [o.words for o in segmented(bagged)] == [o.words for o in logged]


def test_utterance_is_read_and_segmented(tmp_path: Path) -> None:
    path = tmp_path / "log.jsonl"
    path.write_text(json.dumps({"x": 1.0, "y": 2.0, "utterance": "this is the kitchen",
                                "words": ["sink"]}) + "\n", encoding="utf-8")
    (obs,) = read_observations(path)
    assert obs.segmented().words == ["sink", "this", "is", "the", "kitchen"]
    assert obs.segmented().utterance is None


def test_teaching_log_finds_synonyms_shared_names_and_no_fillers() -> None:
    obs, truth = synthetic.teaching_home(1)
    learned = learn("robot", obs, seed=0)
    k = learned.knowledge
    listed = {w for p in k.places for w in p.words}
    assert not listed & set(synthetic.FILLERS)
    assert set(k.source["place_names"]) <= {n for names, _ in synthetic.TEACHING for n in names}
    kitchen = [p for p in k.places if "kitchen" in p.words or "galley" in p.words]
    assert len(kitchen) == 1 and {"kitchen", "galley"} <= set(kitchen[0].words)
    tables = {s.concept for s, t in zip(learned.sessions, truth.sessions, strict=True)
              if t.place == "table"}
    regions = {s.region for s, t in zip(learned.sessions, truth.sessions, strict=True)
               if t.place == "table"}
    assert len(tables) == 1 and len(regions) >= 2
    assert score(learned, truth).concept_ari > 0.9


def test_paper_config_keeps_every_word() -> None:
    obs, _ = synthetic.teaching_home(0, sessions=30)
    said = [o.segmented() for o in obs]
    k = learn("robot", said, config=SpatialConceptConfig(), seed=0).knowledge
    assert "place_names" not in k.source
    assert SpatialConceptConfig().word_weights == "uniform"
    assert SpatialConceptConfig.for_logs().word_weights == "informative"


def test_informative_weights_beat_every_word_a_name_on_fillers() -> None:
    obs, truth = synthetic.teaching_home(2)
    plain = SpatialConceptConfig.for_logs(word_weights="uniform")
    weighed = evaluate(obs, truth, [0])[0][0].concept_ari
    assert weighed > evaluate(obs, truth, [0], config=plain)[0][0].concept_ari


@pytest.mark.slow
def test_real_teaching_log_reaches_the_goals() -> None:
    """SIGVerse V2 (SpCoDataset, MIT): concept ARI >= 0.85 on average and >= 0.8 each,
    7 +- 1 places, both kitchen words in the kitchen's place, from the log alone."""
    obs = read_observations(SPCO / "sigverse_v2.jsonl")
    truth = read_truth(SPCO / "sigverse_v2_truth.json")
    scores = []
    for seed in range(5):
        learned = learn("robot", obs, seed=seed)
        s = score(learned, truth)
        scores.append(s.concept_ari)
        assert s.concept_ari >= 0.8 and 6 <= s.places <= 8
        kitchen = [p for p in learned.knowledge.places if "きっちん" in p.words]
        assert len(kitchen) == 1 and "だいどころ" in kitchen[0].words
        fillers = Counter(w for p in learned.knowledge.places for w in p.words)
        assert not {"ここ", "が", "です", "わ", "だ", "よ"} & set(fillers)
    assert np.mean(scores) >= 0.85


def test_informative_weights_need_a_sweep() -> None:
    with pytest.raises(ValueError, match="needs sweeps"):
        SpatialConceptConfig.for_logs(sweeps=0)
    assert SpatialConceptConfig.for_logs(sweeps=0, word_weights="uniform").sweeps == 0
