"""How well each known label fits a request, by sentence similarity, calibrated.

The request is embedded as a query and every form of every label (the label read as words and
its aliases) as a passage. An embedding model finds some names close to any request, so each
form's similarity is a standard score against its similarities to the neutral everyday
requests of the scoring model's calibration (``relevance.NEUTRAL_REQUESTS``); a label's fit
is the mean over its forms, z-normalised over the home's labels. Vectors and neutral spreads
are kept per embedder and form, so a request costs one embedding after the first.
"""

from __future__ import annotations

import math
import statistics

from onsite.context import PlanningContext
from onsite.language.sentences import Embedder, Vector
from onsite.planning.decompose.relevance import NEUTRAL_REQUESTS, Scores, zscores
from onsite.planning.decompose.words import label_forms

_VECTORS: dict[tuple[str, str], Vector] = {}
_NEUTRAL: dict[str, list[Vector]] = {}
_SPREADS: dict[tuple[str, str], tuple[float, float]] = {}


def dot(a: Vector, b: Vector) -> float:
    return math.fsum(x * y for x, y in zip(a, b, strict=True))


def passage_vectors(forms: list[str], embedder: Embedder) -> dict[str, Vector]:
    """Each text's passage vector, kept per embedder and text for the process."""
    new = [f for f in forms if (embedder.name, f) not in _VECTORS]
    if new:
        for form, vector in zip(new, embedder.passages(new), strict=True):
            _VECTORS[(embedder.name, form)] = vector
    return {f: _VECTORS[(embedder.name, f)] for f in forms}


def _neutral(embedder: Embedder) -> list[Vector]:
    if embedder.name not in _NEUTRAL:
        _NEUTRAL[embedder.name] = embedder.queries(NEUTRAL_REQUESTS)
    return _NEUTRAL[embedder.name]


def spread(vector: Vector, neutral: list[Vector]) -> tuple[float, float]:
    """A form's mean and spread of similarity over the neutral requests."""
    sims = [dot(q, vector) for q in neutral]
    return statistics.fmean(sims), statistics.pstdev(sims) or 1.0


def _spreads(forms: dict[str, Vector], embedder: Embedder) -> dict[str, tuple[float, float]]:
    for form, vector in forms.items():
        if (embedder.name, form) not in _SPREADS:
            _SPREADS[(embedder.name, form)] = spread(vector, _neutral(embedder))
    return {f: _SPREADS[(embedder.name, f)] for f in forms}


def fit_scores(instruction: str, ctx: PlanningContext, embedder: Embedder) -> Scores:
    """Each label's calibrated sentence similarity to the request, z-normalised over labels."""
    forms = label_forms(ctx)
    vectors = passage_vectors(sorted({f for fs in forms.values() for f in fs}), embedder)
    spreads = _spreads(vectors, embedder)
    query = embedder.queries([instruction])[0]
    per_label = {label: statistics.fmean((dot(query, vectors[f]) - spreads[f][0]) / spreads[f][1]
                                         for f in fs) for label, fs in forms.items()}
    return zscores(per_label)


def label_similarity(ctx: PlanningContext, embedder: Embedder) -> dict[str, dict[str, float]]:
    """How close two labels' names are by sentence similarity, without any request: the mean
    cosine over their forms, as a standard score over every pair of the home's labels."""
    forms = label_forms(ctx)
    vectors = passage_vectors(sorted({f for fs in forms.values() for f in fs}), embedder)
    raw = {a: {b: statistics.fmean(dot(vectors[f], vectors[g]) for f in forms[a] for g in forms[b])
               for b in forms if b != a} for a in forms}
    values = [v for row in raw.values() for v in row.values()]
    if len(values) < 2:
        return {a: dict.fromkeys(row, 0.0) for a, row in raw.items()}
    mean, sd = statistics.fmean(values), statistics.pstdev(values) or 1.0
    return {a: {b: (v - mean) / sd for b, v in row.items()} for a, row in raw.items()}
