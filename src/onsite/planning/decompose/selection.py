"""Choosing the set of objects a request needs from each label's evidence.

The best label is inferred when its evidence clears the weak-evidence bar. Another label joins
it when its own evidence plus its support from the best label reaches a share of the best
label's evidence, up to a maximum count. Support is what the robots know and the labels say:
the two objects were seen together in one place (the overlap of their object-presence
probabilities in one robot's places) and the two labels share a word of their names
("pig_doll", "sheep_doll": "doll"). Every inferred object carries its evidence.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from onsite.context import PlanningContext
from onsite.planning.decompose.words import content_stems

Chosen = list[tuple[str, str]]
Scored = dict[str, tuple[float, list[str]]]
Support = Callable[[str, str], tuple[float, list[str]]]


@dataclass(frozen=True)
class InferenceSettings:
    """How evidence is weighed and which labels are kept, chosen on the development set only.

    A best label scoring under ``abstain_below`` was more often wrong than right; in a home with
    few labels, where a standard score over n labels is at most sqrt(n - 1), the bar is at most
    ``abstain_share`` of that. Another label joins the best when its evidence plus support
    reaches ``join_share`` of the best label's evidence (and at least ``floor``), up to
    ``max_objects`` in all; support is ``cooccurrence_weight`` x the overlap of the two objects'
    presence in one robot's places, plus ``shared_word_weight`` when their names share a word.
    With ``fit_bar`` (sentence embeddings at hand), a label joins only when it also fits the
    request by sentence similarity (a calibrated z of at least ``fit_bar``) or shares a kind
    word with the best label: two scorers that agree.
    """

    max_objects: int = 3
    join_share: float = 1.0
    floor: float = 1.0
    cooccurrence_weight: float = 0.25
    shared_word_weight: float = 1.5
    abstain_below: float = 1.4
    abstain_share: float = 1 / 3
    place_weight: float = 1.0
    word_weight: float = 0.5
    fit_bar: float | None = None


DEFAULT_SETTINGS = InferenceSettings()
# With sentence embeddings: chosen by leave-one-set-out over the five request sets
# (benchmarks/everyday.py), the same in four of the five folds.
EMBEDDING_SETTINGS = InferenceSettings(join_share=0.8, floor=1.5, abstain_below=0.5, fit_bar=1.5)


def abstain_bar(labels: int, settings: InferenceSettings) -> float:
    """The score the best label must reach to be inferred, among ``labels`` known labels."""
    return min(settings.abstain_below, settings.abstain_share * math.sqrt(max(labels - 1, 0)))


def no_support(best: str, label: str) -> tuple[float, list[str]]:
    """No support between labels (the selection by evidence alone)."""
    return 0.0, []


def fits(best: str, label: str, fit: dict[str, float] | None,
         settings: InferenceSettings) -> tuple[bool, list[str]]:
    """Whether ``label`` may join ``best`` by the sentence-similarity check, and why."""
    if settings.fit_bar is None or fit is None:
        return True, []
    if name_words(best) & name_words(label):
        return True, []
    z = fit.get(label, 0.0)
    return z >= settings.fit_bar, [f"fits the request (sentence similarity z {z:.1f})"]


def select(scored: Scored, candidates: list[str], settings: InferenceSettings,
           support: Support = no_support, fit: dict[str, float] | None = None) -> Chosen:
    """The best candidate, and those whose evidence plus support from it reaches the join bar
    (and, with ``fit`` and a ``fit_bar``, that fit the request); none when the best scores
    under the weak-evidence bar."""
    ranked = sorted((lb for lb in candidates if lb in scored), key=lambda lb: -scored[lb][0])
    if not ranked or scored[ranked[0]][0] < abstain_bar(len(scored), settings):
        return []
    best, top = ranked[0], scored[ranked[0]][0]
    chosen = [(best, f"{'; '.join(scored[best][1])} (score {top:.2f}, rank 1 of {len(ranked)})")]
    bar = max(settings.join_share * top, settings.floor)
    joined = [(lb, *support(best, lb)) for lb in ranked[1:]]
    joined.sort(key=lambda j: -(scored[j[0]][0] + j[1]))
    for label, extra, why in joined:
        total = scored[label][0] + extra
        if len(chosen) >= settings.max_objects or total < bar:
            break
        agrees, fit_why = fits(best, label, fit, settings)
        if not agrees:
            continue
        reasons = "; ".join([*scored[label][1], *why, *fit_why])
        chosen.append((label, f"{reasons} (score {scored[label][0]:.2f}, with support "
                              f"{total:.2f}, joins {best} at {bar:.2f}; rank "
                              f"{ranked.index(label) + 1} of {len(ranked)})"))
    return chosen


def seen_together(ctx: PlanningContext, a: str, b: str) -> tuple[float, str]:
    """How much two objects were seen in the same places, by one robot: the overlap of their
    presence probabilities (0 to 1), the best robot's, and the place they share most."""
    best, where = 0.0, ""
    for robot, view in ctx.active().items():
        seen = view.knowledge.objects
        if a not in seen or b not in seen:
            continue
        pa, pb = seen[a].presence, seen[b].presence
        shared = {p: min(v, pb.get(p, 0.0)) for p, v in pa.items()}
        overlap = sum(shared.values())
        if shared and overlap > best:
            best, where = overlap, f"{max(shared, key=lambda p: shared[p])} ({robot})"
    return best, where


# Words of a name that say what holds the thing, not what kind of thing it is: two labels that
# share one ("cracker_box", "pudding_box") are no closer for it.
CONTAINERS = frozenset({"box", "bag", "bottle", "can", "jar", "pack", "packet", "carton", "tin",
                        "tube", "base", "case", "kit", "set", "container", "holder"})


def name_words(label: str) -> set[str]:
    """The content words of a label's own name that tell its kind ("pig_doll" -> {"pig",
    "doll"}; "cracker_box" -> {"cracker"})."""
    return set(content_stems(label.replace("_", " "))) - CONTAINERS


def support_in(ctx: PlanningContext, settings: InferenceSettings) -> Support:
    """The support of ``label`` from the best label ``best`` in this home, with its reasons."""
    def support(best: str, label: str) -> tuple[float, list[str]]:
        value, why = 0.0, []
        overlap, where = seen_together(ctx, best, label)
        if overlap > 0 and settings.cooccurrence_weight > 0:
            value += settings.cooccurrence_weight * overlap
            why.append(f"seen with {best} in {where} ({overlap:.2f})")
        shared = sorted(name_words(best) & name_words(label))
        if shared and settings.shared_word_weight > 0:
            value += settings.shared_word_weight
            why.append(f"a '{shared[0]}' like {best}")
        return value, why

    return support
