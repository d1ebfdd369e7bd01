"""Closed-set scoring of the known labels with a scoring model, calibrated.

Each phrasing asks, in its own words, which object the request needs, and scores every label
(read as words) as the answer. A small model prefers some labels whatever is asked, so each
label's log-probability is contrasted with its scores for a fixed set of neutral everyday
requests (a standard score per label: the neutral-request contrast, with many neutral
requests). The calibrated scores are z-normalised over the labels per phrasing and averaged
over the phrasings. The neutral requests' scores depend only on the model and the labels:
they are computed once per process (and the model's response cache keeps them across runs).
"""

from __future__ import annotations

import logging
import statistics
import weakref

from onsite.language import ChatModel
from onsite.language.types import Message
from onsite.planning.view import PlanningContext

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
log = logging.getLogger(__name__)
Scores = dict[str, float]
Baseline = dict[str, tuple[float, float]]
_BASELINES: weakref.WeakKeyDictionary[ChatModel, dict[tuple[str, ...], Baseline]] = (
    weakref.WeakKeyDictionary())


def _pair(question: str, answer: str, request: str) -> list[Message]:
    return [{"role": "user", "content": question.format(request)},
            {"role": "assistant", "content": answer}]


def logprobs(request: str, labels: list[str], model: ChatModel,
             phrasing: tuple[str, str]) -> Scores:
    """One phrasing: the log-probability of each label (read as words) as the answer."""
    question, answer = phrasing
    scores = model.score(_pair(question, answer, request),
                         [" " + lb.replace("_", " ") for lb in labels])
    return dict(zip(labels, scores, strict=True))


def baseline(labels: list[str], model: ChatModel, phrasing: tuple[str, str]) -> Baseline:
    """Each label's mean and spread over the neutral requests (computed once per model)."""
    memo = _BASELINES.setdefault(model, {})
    key = (*phrasing, *labels)
    if key not in memo:
        log.info("calibrating %d labels on %d neutral requests", len(labels), len(NEUTRAL_REQUESTS))
        rows = [logprobs(r, labels, model, phrasing) for r in NEUTRAL_REQUESTS]
        memo[key] = {lb: (statistics.fmean(r[lb] for r in rows),
                          statistics.pstdev([r[lb] for r in rows]) or 1.0) for lb in labels}
    return memo[key]


def zscores(values: Scores) -> Scores:
    """Standard scores over the labels (all zero when they are all equal)."""
    spread = statistics.pstdev(values.values()) if len(values) > 1 else 0.0
    mean = statistics.fmean(values.values())
    return {k: (v - mean) / spread if spread > 0 else 0.0 for k, v in values.items()}


def relevance(instruction: str, ctx: PlanningContext, model: ChatModel,
              phrasings: list[tuple[str, str]] | None = None) -> Scores:
    """Each label's calibrated relevance to the request, averaged over the phrasings."""
    chosen = phrasings or PHRASINGS
    labels = sorted(ctx.labels)
    total = dict.fromkeys(labels, 0.0)
    for phrasing in chosen:
        base = baseline(labels, model, phrasing)
        mine = logprobs(instruction, labels, model, phrasing)
        calibrated = {lb: (mine[lb] - base[lb][0]) / base[lb][1] for lb in labels}
        for label, z in zscores(calibrated).items():
            total[label] += z / len(chosen)
    return total
