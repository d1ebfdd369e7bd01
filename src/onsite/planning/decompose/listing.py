"""The model's own list of things a request needs, grounded to the known labels.

A small model asked to complete a few-shot list ("Request: ... / Things to bring:") writes
sensible free-text items ("soap, water, towels"). Those items are untrusted: each is grounded to
the home's labels, by the lexicon (an item that is a label, alias or plural, or contains one)
or by sentence similarity between the item and each label's forms (noun to noun), and an item
that grounds to no label is dropped. Only known labels can result.
"""

from __future__ import annotations

import re

from onsite.context import PlanningContext
from onsite.language.sentences import Embedder
from onsite.planning.decompose.fit import dot, passage_vectors
from onsite.planning.decompose.lexicon import Lexicon
from onsite.planning.decompose.words import label_forms

# Two generic examples, about no home's objects and written for no request set.
LIST_PROMPT = """\
Request: I'm going to fix my bike.
Things to bring: wrench, pump, oil, rag

Request: It's my turn to walk the dog.
Things to bring: leash, ball, treats

Request: {request}
Things to bring:"""
MAX_ITEMS = 8
MAX_WORDS = 4
_ARTICLE = re.compile(r"^(?:a|an|the|some|my|your|of)\s+")
_ITEM = re.compile(r"^[a-z][a-z' -]*$")
Similarity = dict[str, dict[str, float]]


def list_prompt(instruction: str) -> str:
    """The plain-completion prompt whose continuation is the model's list."""
    return LIST_PROMPT.format(request=" ".join(instruction.split()))


def parse_items(text: str) -> list[str]:
    """The distinct items of a generated list line: lower-case, articles off, at most
    ``MAX_WORDS`` words each and ``MAX_ITEMS`` in all; anything else is dropped."""
    line = text.strip().split("\n")[0].lower()
    out: list[str] = []
    for raw in re.split(r",|;|\band\b|\bor\b", line):
        item = _ARTICLE.sub("", raw.strip(" .!?\"")).strip()
        if item and _ITEM.match(item) and len(item.split()) <= MAX_WORDS and item not in out:
            out.append(item)
    return out[:MAX_ITEMS]


def item_similarity(items: list[str], ctx: PlanningContext, embedder: Embedder | None) -> Similarity:
    """Per item, per label: 1.0 when the lexicon finds the label in the item, else (with an
    embedder) the best cosine between the item and the label's forms, else 0."""
    lexicon = Lexicon(ctx.labels)
    forms = label_forms(ctx)
    flat = sorted({f for fs in forms.values() for f in fs} | set(items))
    vectors = passage_vectors(flat, embedder) if embedder is not None and items else {}
    out: Similarity = {}
    for item in items:
        named = set(lexicon.find(item))
        out[item] = {lb: 1.0 if lb in named else
                     max((dot(vectors[item], vectors[f]) for f in fs), default=0.0)
                     if vectors else 0.0 for lb, fs in forms.items()}
    return out


def grounded(similarity: Similarity, bar: float) -> dict[str, str]:
    """The labels the items ground to, each with the first item that named it: an item grounds
    to its most similar label when that similarity reaches ``bar`` (a lexicon match is 1.0)
    and is above 0 (an item nothing matched grounds nowhere)."""
    out: dict[str, str] = {}
    for item, sims in similarity.items():
        if not sims:
            continue
        label = max(sims, key=lambda lb: sims[lb])
        if sims[label] >= bar and sims[label] > 0 and label not in out:
            out[label] = item
    return out


def votes(lists: list[Similarity], bar: float) -> dict[str, tuple[float, str]]:
    """Per label: the share of the lists whose items ground to it, and the item first naming it."""
    out: dict[str, tuple[float, str]] = {}
    for sims in lists:
        for label, item in grounded(sims, bar).items():
            share, first = out.get(label, (0.0, item))
            out[label] = (share + 1 / len(lists), first)
    return out
