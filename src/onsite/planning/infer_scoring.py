"""Closed-set scoring of the known labels with a scoring model, calibrated.

Each phrasing asks, in its own words, which object the request needs, and scores every name of
every label as the answer; the score is contrasted with the same phrasing about a neutral
request (PMI), so labels the model likes whatever is asked do not win. Scores are z-normalised
over the labels per phrasing and averaged over the phrasings.
"""

from __future__ import annotations

import statistics

from onsite.language import ChatModel
from onsite.language.types import Message
from onsite.planning.view import PlanningContext

# (question about the request, start of the answer); "{}" is the request.
PHRASINGS: list[tuple[str, str]] = [
    ('The user says: "{}" What should the robot bring?', "The robot should bring the"),
    ("{} Which one thing from the house do I need?", "You need the"),
    ('A person at home says: "{}" To help, a robot fetches an object.', "The robot fetches the"),
]
NEUTRAL = "..."


def label_names(label: str, aliases: list[str]) -> list[str]:
    """The names a label is scored by: the label read as words, then its aliases."""
    return list(dict.fromkeys([label.replace("_", " "), *aliases]))


def _pair(question: str, answer: str, request: str) -> list[Message]:
    return [{"role": "user", "content": question.format(request)},
            {"role": "assistant", "content": answer}]


def pmi_by_label(instruction: str, ctx: PlanningContext, model: ChatModel,
                 phrasing: tuple[str, str]) -> dict[str, float]:
    """One phrasing: each label's best PMI over its names."""
    flat = [(lb, n) for lb, al in ctx.labels.items() for n in label_names(lb, al)]
    question, answer = phrasing
    scores = model.score(_pair(question, answer, instruction), [f" {n}" for _, n in flat],
                         neutral=_pair(question, answer, NEUTRAL))
    best: dict[str, float] = {}
    for (label, _), s in zip(flat, scores, strict=True):
        best[label] = max(best.get(label, -1e9), s)
    return best


def zscores(values: dict[str, float]) -> dict[str, float]:
    """Standard scores over the labels (all zero when they are all equal)."""
    spread = statistics.pstdev(values.values()) if len(values) > 1 else 0.0
    mean = statistics.fmean(values.values())
    return {k: (v - mean) / spread if spread > 0 else 0.0 for k, v in values.items()}


def relevance(instruction: str, ctx: PlanningContext, model: ChatModel,
              phrasings: list[tuple[str, str]] | None = None) -> dict[str, float]:
    """Each label's calibrated relevance to the request: mean z-scored PMI over the phrasings."""
    chosen = phrasings or PHRASINGS
    total: dict[str, float] = dict.fromkeys(ctx.labels, 0.0)
    for phrasing in chosen:
        for label, z in zscores(pmi_by_label(instruction, ctx, model, phrasing)).items():
            total[label] += z / len(chosen)
    return total
