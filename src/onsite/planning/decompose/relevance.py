"""Closed-set scoring of the known labels with a scoring model, calibrated.

Each phrasing asks, in its own words, which object the request needs, and scores every form of
every label (the label read as words, and each of its aliases) as the answer. A small model
prefers some words whatever is asked, so each form's log-probability is contrasted with its
scores for a fixed set of neutral everyday requests (a standard score per form: the
neutral-request contrast, with many neutral requests). A label's score is the mean over its
forms ("muscat", "grapes", ...); the scores are z-normalised over the labels per phrasing and
averaged over the phrasings. A form's neutral scores depend only on the model, the phrasing and
the form: the model keeps them per form (in memory, in its response cache, and in the tables
shipped for the embedded model), so a new home costs only the forms never calibrated before.
"""

from __future__ import annotations

import statistics

from onsite.context import PlanningContext
from onsite.language import ChatModel
from onsite.language.types import Message
from onsite.planning.decompose.words import forms_of, label_forms

# (question about the request, start of the answer); "{}" is the request.
PHRASINGS: list[tuple[str, str]] = [
    ('The user says: "{}" What should the robot bring?', "The robot should bring the"),
    ("{} Which one thing from the house do I need?", "You need the"),
    ('Someone says: "{}" Which object would help them most?', "The most helpful object is the"),
]
# Everyday requests about nothing in particular: what a label scores for any request.
NEUTRAL_REQUESTS: list[str] = [
    "I'm cold.", "I want to relax.", "Let's cook dinner.", "I need to clean the house.",
    "Time for bed.", "I'm bored.", "I'm going out.", "I have work to do.", "It's my birthday.",
    "I want to exercise.", "I'm tired.", "Guests are coming over.", "I need to fix something.",
    "It's hot today.", "Help me, please.", "I'm waiting for a phone call.",
    "I want to listen to music.", "I have a meeting soon.", "The floor is dirty.",
    "I want to paint a picture.", "I'm feeling lonely.", "Let's play a game.",
    "I need to write a letter.", "It's cold outside.", "My back hurts.",
    "I'm getting ready for work.", "The kids are home.", "I need to do the laundry.",
    "It's Sunday morning.", "We are having a party tonight.", "I just woke up.",
    "It's been a long day.",
]
Scores = dict[str, float]
Baseline = dict[str, tuple[float, float]]


def _pair(question: str, answer: str, request: str) -> list[Message]:
    return [{"role": "user", "content": question.format(request)},
            {"role": "assistant", "content": answer}]


def logprobs(request: str, forms: list[str], model: ChatModel,
             phrasing: tuple[str, str]) -> Scores:
    """One phrasing: the log-probability of each form (words) as the answer."""
    question, answer = phrasing
    scores = model.score(_pair(question, answer, request), [" " + f for f in forms])
    return dict(zip(forms, scores, strict=True))


def neutral_prompts(phrasing: tuple[str, str]) -> list[list[Message]]:
    """One phrasing's prompts for the neutral requests."""
    return [_pair(*phrasing, request) for request in NEUTRAL_REQUESTS]


def baseline(forms: list[str], model: ChatModel, phrasing: tuple[str, str]) -> Baseline:
    """Each form's mean and spread over the neutral requests (kept per form by the model:
    only forms it has not calibrated yet are scored)."""
    spreads = model.score_spread(neutral_prompts(phrasing), [" " + f for f in forms])
    return {f: (mean, sd or 1.0) for f, (mean, sd) in zip(forms, spreads, strict=True)}


def all_forms(labels: dict[str, list[str]]) -> list[str]:
    """Every form of the labels (with their aliases), once each."""
    return sorted({f for fs in forms_of(labels).values() for f in fs})


def uncalibrated(labels: dict[str, list[str]], model: ChatModel,
                 phrasings: list[tuple[str, str]] | None = None) -> list[str]:
    """The forms the model has no baseline for yet, in some phrasing (those a first request
    would calibrate)."""
    forms = all_forms(labels)
    missing = {o.removeprefix(" ") for p in phrasings or PHRASINGS
               for o in model.unknown_spreads(neutral_prompts(p), [" " + f for f in forms])}
    return [f for f in forms if f in missing]


def calibrate(labels: dict[str, list[str]], model: ChatModel,
              phrasings: list[tuple[str, str]] | None = None) -> None:
    """Calibrate every form of the labels ahead of the first request."""
    for phrasing in phrasings or PHRASINGS:
        baseline(all_forms(labels), model, phrasing)


def zscores(values: Scores) -> Scores:
    """Standard scores over the labels (all zero when they are all equal)."""
    spread = statistics.pstdev(values.values()) if len(values) > 1 else 0.0
    mean = statistics.fmean(values.values())
    return {k: (v - mean) / spread if spread > 0 else 0.0 for k, v in values.items()}


def relevance(instruction: str, ctx: PlanningContext, model: ChatModel,
              phrasings: list[tuple[str, str]] | None = None) -> Scores:
    """Each label's calibrated relevance to the request, averaged over the phrasings."""
    chosen = phrasings or PHRASINGS
    forms = label_forms(ctx)
    flat = all_forms(ctx.labels)
    total = dict.fromkeys(forms, 0.0)
    for phrasing in chosen:
        base = baseline(flat, model, phrasing)
        mine = logprobs(instruction, flat, model, phrasing)
        calibrated = {f: (mine[f] - base[f][0]) / base[f][1] for f in flat}
        per_label = {lb: statistics.fmean(calibrated[f] for f in fs) for lb, fs in forms.items()}
        for label, z in zscores(per_label).items():
            total[label] += z / len(chosen)
    return total
