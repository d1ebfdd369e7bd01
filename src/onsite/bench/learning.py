"""Scoring learned spatial concepts against ground-truth labels, as the SpCo literature does.

The adjusted Rand index (ARI) of the sessions' concepts against the true place categories and
of their regions against the true place instances; the number of places learned against the
number of true categories; the mean P(true place | object) over labelled objects.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
from pydantic import BaseModel, ValidationError

from onsite.errors import UsageError, first_problem
from onsite.knowledge import parse_json
from onsite.limits import check_shape, one_line, read_text_file
from onsite.spatial_concepts.config import SpatialConceptConfig
from onsite.spatial_concepts.learn_knowledge import Learned, learn
from onsite.spatial_concepts.observations import Observation
from onsite.spatial_concepts.synthetic import (
    Log,
    LogTruth,
    building,
    lab_floor,
    office_floor,
    shared_names_home,
    teaching_home,
)

MAX_TRUTH_BYTES = 64_000_000


def adjusted_rand_index(a: Sequence[object], b: Sequence[object]) -> float:
    """ARI of two labelings of the same items (Hubert and Arabie); 1 for identical partitions."""
    if len(a) != len(b):
        raise ValueError("labelings differ in length")
    _, ai = np.unique(np.asarray(a, dtype=str), return_inverse=True)
    _, bi = np.unique(np.asarray(b, dtype=str), return_inverse=True)
    table = np.zeros((ai.max(initial=0) + 1, bi.max(initial=0) + 1))
    np.add.at(table, (ai, bi), 1.0)
    pairs = _pairs(table).sum()
    rows, cols, total = _pairs(table.sum(axis=1)).sum(), _pairs(table.sum(axis=0)).sum(), _pairs(
        np.array([len(a)], dtype=float)).sum()
    expected = rows * cols / total if total else 0.0
    maximum = (rows + cols) / 2.0
    return 1.0 if maximum == expected else float((pairs - expected) / (maximum - expected))


def _pairs(n: np.ndarray) -> np.ndarray:
    """n choose 2, elementwise."""
    out: np.ndarray = n * (n - 1.0) / 2.0
    return out


class LearningScore(BaseModel):
    """One learned model against the truth."""

    concept_ari: float
    region_ari: float
    places: int
    true_places: int
    concepts: int
    regions: int
    true_regions: int
    presence_of_true_place: float | None


def score(learned: Learned, truth: LogTruth) -> LearningScore:
    """Compare every session's assignment and the object table with the truth."""
    if len(truth.sessions) != len(learned.sessions):
        raise UsageError(f"the truth has {len(truth.sessions)} sessions, the log "
                         f"{len(learned.sessions)}; give one truth entry per session")
    concepts = [s.concept for s in learned.sessions]
    regions = [s.region for s in learned.sessions]
    k = learned.knowledge
    hits = [k.objects[o].presence.get(p, 0.0) for o, p in truth.objects.items() if o in k.objects]
    return LearningScore(
        concept_ari=round(adjusted_rand_index(concepts, [t.place for t in truth.sessions]), 4),
        region_ari=round(adjusted_rand_index(regions, [t.region for t in truth.sessions]), 4),
        places=len(k.places), true_places=len({t.place for t in truth.sessions}),
        concepts=len(set(concepts)), regions=len(set(regions)),
        true_regions=len({t.region for t in truth.sessions}),
        presence_of_true_place=round(float(np.mean(hits)), 4) if hits else None,
    )


SYNTHETIC = ("office_floor", "building", "shared_names_home", "teaching_home", "lab_floor")


def read_truth(path: Path) -> LogTruth:
    """A ground-truth JSON file (``{"sessions": [{"place", "region"}], "objects": {...}}``)."""
    data = parse_json(read_text_file(path, "truth file", MAX_TRUTH_BYTES), str(path))
    check_shape(data, str(path))
    try:
        return LogTruth.model_validate(data)
    except ValidationError as err:
        where, msg = first_problem(err)
        raise UsageError(one_line(f"{path}: {where}: {msg}")) from err


def synthetic_log(name: str, seed: int, features: int = 0, unit: float = 1.0) -> Log:
    """One of the realistic generated logs, by name."""
    makers = {"office_floor": office_floor, "building": building,
              "shared_names_home": shared_names_home, "teaching_home": teaching_home,
              "lab_floor": lab_floor}
    if name not in makers:
        raise UsageError(f"unknown log {name!r}; use one of {', '.join(SYNTHETIC)}")
    return makers[name](seed, features=features, unit=unit)


def evaluate(
    observations: Sequence[Observation], truth: LogTruth, seeds: Sequence[int], *,
    place_words: Sequence[str] | None = None, config: SpatialConceptConfig | None = None,
    progress: Callable[[int, int], None] | None = None,
) -> tuple[list[LearningScore], Learned]:
    """Learn the log once per seed and score each model; also return the first seed's model."""
    if len(truth.sessions) != len(observations):
        raise UsageError(f"the truth has {len(truth.sessions)} sessions, the log "
                         f"{len(observations)}; give one truth entry per session")
    words = list(place_words) if place_words else list(dict.fromkeys(
        t.place for t in truth.sessions))
    scores, first = [], None
    for n, seed in enumerate(seeds, 1):
        learned = learn("robot", observations, place_words=words, config=config, seed=seed)
        scores.append(score(learned, truth))
        first = first or learned
        if progress is not None:
            progress(n, len(seeds))
    assert first is not None
    return scores, first


def summary(scores: Sequence[LearningScore]) -> dict[str, float | None]:
    """Mean of every figure over the seeds."""
    out: dict[str, float | None] = {}
    for key in LearningScore.model_fields:
        values = [getattr(s, key) for s in scores if getattr(s, key) is not None]
        out[key] = round(float(np.mean(values)), 4) if values else None
    return out
