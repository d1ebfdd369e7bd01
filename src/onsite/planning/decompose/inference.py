"""Inferring the objects of a request that names none, from what the robots know.

Evidence per known label: the model's calibrated relevance (closed-set scoring, several
phrasings, contrasted with a neutral request), the robots' own place words (a request about
a bath points at the place whose words include "bath", and at the objects seen there), and
the label's own words ("toy" in car_toy). The best label is kept, and the others that score
close to it; when even the best scores weakly, nothing is inferred and the note says what to
add. A request that asks for a particular thing no robot knows ("find a unicorn") infers
nothing and says so; the thresholds were chosen on the development requests.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from onsite.context import PlanningContext
from onsite.language import ChatModel
from onsite.planning.decompose.relevance import relevance, uncalibrated
from onsite.planning.decompose.words import (
    asked_for,
    content_stems,
    label_words,
    place_hits,
    place_support,
    stem,
)
from onsite.planning.events import Calibrating, Events, Ranked, UnknownObject, WeakEvidence

Chosen = list[tuple[str, str]]


@dataclass(frozen=True)
class InferenceSettings:
    """How evidence is weighed and how many labels are kept (chosen on the development set:
    a second object within ``margin`` of the best cost more precision than it added; a best
    label scoring under ``abstain_below`` was more often wrong than right; in a home with few
    labels, where a standard score over n labels is at most sqrt(n - 1), the bar is at most
    ``abstain_share`` of that)."""

    max_objects: int = 1
    margin: float = 0.1
    floor: float = 1.0
    abstain_below: float = 1.4
    abstain_share: float = 1 / 3
    place_weight: float = 1.0
    word_weight: float = 0.5


DEFAULT_SETTINGS = InferenceSettings()


@dataclass(frozen=True)
class Inference:
    """The inferred objects with their reasons, or none and why."""

    objects: Chosen
    note: str | None = None


def unknown_note(named: list[str], ctx: PlanningContext) -> str:
    """The message for a request that asks for something no robot knows."""
    known = ", ".join(sorted(ctx.labels))
    return (f"no robot knows '{' '.join(named)}': ask for one of the known objects ({known}) "
            f"or say what it is for")


def candidates_for(instruction: str, ctx: PlanningContext) -> tuple[list[str], str | None]:
    """The labels inference may choose from: all, or those a named category word fits
    ("bring me a toy"); none, with a note, when the named thing is unknown to every robot."""
    named = asked_for(instruction)
    if not named:
        return list(ctx.labels), None
    said = {stem(w) for w in named}
    related = [lb for lb, words in label_words(ctx).items() if words & said]
    return (related, None) if related else ([], unknown_note(named, ctx))


def evidence(instruction: str, ctx: PlanningContext, model: ChatModel,
             settings: InferenceSettings) -> dict[str, tuple[float, list[str]]]:
    """Each label's combined score and the reasons behind it."""
    rel = relevance(instruction, ctx, model)
    places = place_support(place_hits(instruction, ctx), ctx)
    said = set(content_stems(instruction))
    words = label_words(ctx)
    out: dict[str, tuple[float, list[str]]] = {}
    for label, z in rel.items():
        score, why = z, [f"relevance z {z:.1f}"]
        if label in places:
            score += settings.place_weight * places[label][0]
            why.append(places[label][1])
        shared = sorted(words[label] & said)
        if shared:
            score += settings.word_weight
            why.append(f"the request says '{shared[0]}'")
        out[label] = (score, why)
    return out


def weak_note(instruction: str, label: str, score: float) -> str:
    """The message for a request whose best label scores too weakly to be inferred."""
    return (f"not sure which object '{instruction.strip()}' needs (the best guess, {label}, "
            f"scores only {score:.2f}): name the object or say what it is for")


def abstain_bar(labels: int, settings: InferenceSettings) -> float:
    """The score the best label must reach to be inferred, among ``labels`` known labels."""
    return min(settings.abstain_below, settings.abstain_share * math.sqrt(max(labels - 1, 0)))


def select(scored: dict[str, tuple[float, list[str]]], candidates: list[str],
           settings: InferenceSettings) -> Chosen:
    """The best candidate, and those within ``margin`` of it and above ``floor``; none when
    the best scores under ``abstain_below``."""
    ranked = sorted((lb for lb in candidates if lb in scored), key=lambda lb: -scored[lb][0])
    if not ranked or scored[ranked[0]][0] < abstain_bar(len(scored), settings):
        return []
    top = scored[ranked[0]][0]
    keep = [lb for lb in ranked if scored[lb][0] >= max(top - settings.margin, settings.floor)]
    keep = (keep or ranked[:1])[: settings.max_objects]
    return [(lb, f"{'; '.join(scored[lb][1])} (score {scored[lb][0]:.2f}, rank "
                 f"{ranked.index(lb) + 1} of {len(ranked)})") for lb in keep]


def infer_scored(instruction: str, ctx: PlanningContext, model: ChatModel, events: Events,
                 settings: InferenceSettings = DEFAULT_SETTINGS) -> Inference:
    """Infer with a scoring model (the embedded path)."""
    candidates, note = candidates_for(instruction, ctx)
    if note is not None:
        events.append(UnknownObject(note=note))
        return Inference([], note)
    new = uncalibrated(ctx.labels, model)
    if new:
        events.append(Calibrating(forms=new, note=f"calibrating {len(new)} object name(s) new to "
                                                  "this model, once (onsite calibrate does it "
                                                  "ahead of the first request)"))
    scored = evidence(instruction, ctx, model, settings)
    ranked = sorted(scored.items(), key=lambda kv: -kv[1][0])
    events.append(Ranked(top=[(lb, round(s, 2)) for lb, (s, _) in ranked[:6]]))
    chosen = select(scored, candidates, settings)
    if chosen or not candidates:
        return Inference(chosen)
    best = max(candidates, key=lambda lb: scored[lb][0])
    events.append(WeakEvidence(best=best))
    return Inference([], weak_note(instruction, best, scored[best][0]))
