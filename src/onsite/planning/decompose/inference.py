"""Inferring the objects of a request that names none, from what the robots know.

Evidence per known label: the model's calibrated relevance (closed-set scoring, several
phrasings, contrasted with a neutral request), the robots' own place words (a request about
a bath points at the place whose words include "bath", and at the objects seen there), and
the label's own words ("toy" in car_toy). The best label is kept, and the others whose
evidence, with their support from it (seen together, a shared name word), reaches it
(``selection``); when even the best scores weakly, nothing is inferred and the note says what
to add. A request that asks for a particular thing no robot knows ("find a unicorn") infers
nothing and says so; the thresholds were chosen on the development requests.
"""

from __future__ import annotations

from dataclasses import dataclass

from onsite.context import PlanningContext
from onsite.language import ChatModel
from onsite.language.sentences import Embedder
from onsite.planning.decompose.fit import fit_scores
from onsite.planning.decompose.relevance import relevance, uncalibrated
from onsite.planning.decompose.selection import (
    DEFAULT_SETTINGS,
    EMBEDDING_SETTINGS,
    Chosen,
    InferenceSettings,
    abstain_bar,
    select,
    support_in,
)
from onsite.planning.decompose.words import (
    asked_for,
    content_stems,
    label_words,
    labels_fitting,
    place_hits,
    place_support,
)
from onsite.planning.events import Calibrating, Events, Ranked, UnknownObject, WeakEvidence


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
    """The labels inference may choose from: all, or those a named word fits ("bring me a toy");
    all for a kind of thing no label names ("bring me a snack"); none, with a note, when the
    named thing is unknown to every robot."""
    named = asked_for(instruction)
    if not named:
        return list(ctx.labels), None
    fitting = labels_fitting(named, ctx)
    return (fitting, None) if fitting is not None else ([], unknown_note(named, ctx))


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


def infer_scored(instruction: str, ctx: PlanningContext, model: ChatModel, events: Events,
                 settings: InferenceSettings | None = None,
                 embedder: Embedder | None = None) -> Inference:
    """Infer with a scoring model (the embedded path); with a sentence ``embedder``, the other
    labels join only when they also fit the request by sentence similarity (settings default
    to those chosen for each case)."""
    if settings is None:
        settings = EMBEDDING_SETTINGS if embedder is not None else DEFAULT_SETTINGS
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
    fit = fit_scores(instruction, ctx, embedder) if embedder is not None else None
    chosen = select(scored, candidates, settings, support_in(ctx, settings), fit)
    if chosen or not candidates:
        return Inference(chosen)
    best = max(candidates, key=lambda lb: scored[lb][0])
    events.append(WeakEvidence(best=best))
    return Inference([], weak_note(instruction, best, scored[best][0]))


__all__ = ["DEFAULT_SETTINGS", "EMBEDDING_SETTINGS", "Chosen", "Inference", "InferenceSettings",
           "abstain_bar", "candidates_for", "evidence", "infer_scored", "select", "unknown_note", "weak_note"]
