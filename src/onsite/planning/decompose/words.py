"""Words of a request against what the robots know: place words, label words, asked-for things.

No language model here: plain word matching with a light stemmer. ``asked_for`` finds the thing
a request explicitly asks to fetch ("bring me my laptop"); ``place_hits`` finds the places whose
learned words the request uses ("a bath" -> the bathroom); ``label_words`` splits labels and
aliases into words ("toy" is a word of car_toy).
"""

from __future__ import annotations

import re
from dataclasses import dataclass

from onsite.context import PlanningContext
from onsite.planning.decompose.lexicon import tokens

FETCH_VERBS = frozenset({"find", "bring", "fetch", "grab", "get", "give", "hand", "pass",
                         "locate", "retrieve", "deliver"})
_SKIP = frozenset({"me", "us", "him", "her", "them", "my", "the", "a", "an", "some", "our", "your",
                   "his", "their", "this", "that", "these", "those", "please", "quickly", "over",
                   "for", "kindly", "one", "of", "back"})
GENERIC = frozenset({"something", "anything", "everything", "nothing", "stuff", "thing", "things",
                     "what", "whatever", "ready", "it", "all", "help", "rid", "going", "out", "up",
                     "together", "dressed", "started", "here", "there", "which", "whichever",
                     "ever", "more", "few", "lot", "lots", "to", "is", "are", "in", "on", "and",
                     "so", "because", "from", "with", "at", "by", "now", "too", "as", "if", "or"})
_ASKING = frozenset({"you", "please", "and", "then", "also", "just", "go", "kindly", "now", "robot"})
_CLAUSE = re.compile(r"[.?!,;:]")
_STOP = GENERIC | _SKIP | frozenset({"i", "i'm", "im", "you", "we", "be", "am", "was", "do", "want",
                                     "need", "like", "would", "could", "can", "let", "make", "very",
                                     "just", "after", "before", "while", "when", "not", "no", "m",
                                     "d", "s", "ll", "t", "ve", "re", "room", "place", "area"})


def stem(word: str) -> str:
    """A light English stemmer: plural endings off ("dishes" -> "dish", "berries" -> "berry")."""
    if len(word) > 4 and word.endswith("ies"):
        return word[:-3] + "y"
    if len(word) > 4 and word.endswith(("sses", "shes", "ches", "xes")):
        return word[:-2]
    if len(word) > 3 and word.endswith("s") and not word.endswith("ss"):
        return word[:-1]
    return word


def content_stems(text: str) -> list[str]:
    """The stems of the words of ``text`` that carry meaning (no function or filler words)."""
    return [stem(w) for w in tokens(text) if w not in _STOP and len(w) > 1]


def asked_for(instruction: str) -> list[str]:
    """The words of the thing a fetch request names ("bring me my laptop" -> ["laptop"]), if any.

    Empty when the request names no particular thing ("get me something to drink", "get ready").
    """
    for clause in _CLAUSE.split(instruction):
        phrase = _named_in(tokens(clause))
        if phrase:
            return phrase
    return []


def _named_in(words: list[str]) -> list[str]:
    """The noun phrase after the first fetch verb (or "where is") of one clause."""
    for i, w in enumerate(words):
        where = w == "where" and i + 1 < len(words) and words[i + 1] in {"is", "are"}
        if not where and (w not in FETCH_VERBS or not _addressed(words, i)):
            continue
        j = i + 2 if where else i + 1
        while j < len(words) and words[j] in _SKIP:
            j += 1
        phrase: list[str] = []
        while j < len(words) and words[j] not in GENERIC | _SKIP | FETCH_VERBS:
            phrase.append(words[j])
            j += 1
        if phrase:
            return phrase
    return []


def _addressed(words: list[str], i: int) -> bool:
    """Whether the verb at ``i`` asks the robot ("bring ...", "could you bring", "I'd like you
    to bring") rather than tells what the user does ("I need to find my way")."""
    before = words[max(0, i - 2):i]
    return not before or before[-1] in _ASKING or before == ["you", "to"]


def label_forms(ctx: PlanningContext) -> dict[str, list[str]]:
    """Each label's forms as words: the label ("fruits juice") and its aliases ("juice")."""
    return forms_of(ctx.labels)


def forms_of(labels: dict[str, list[str]]) -> dict[str, list[str]]:
    """Each label's forms as words, for labels with their aliases."""
    out: dict[str, list[str]] = {}
    for label, aliases in sorted(labels.items()):
        names = [label.replace("_", " "), *aliases]
        out[label] = list(dict.fromkeys(n.strip().lower() for n in names if n.strip()))
    return out


def label_words(ctx: PlanningContext) -> dict[str, set[str]]:
    """Each label's word stems, from the label and its aliases."""
    return {label: {stem(w) for form in forms for w in tokens(form)}
            for label, forms in label_forms(ctx).items()}


@dataclass(frozen=True)
class PlaceHit:
    """A place whose words the request uses: which robot, which place, which word, how strongly."""

    robot: str
    place: str
    word: str
    strength: float


def place_hits(instruction: str, ctx: PlanningContext, floor: float = 0.3) -> list[PlaceHit]:
    """Places (of active robots) whose learned words the request uses; ``strength`` in (0, 1]
    is the word's weight relative to the place's top word (weak, noisy words are left out)."""
    said = set(content_stems(instruction))
    hits: list[PlaceHit] = []
    for robot, view in ctx.active().items():
        for place in view.knowledge.places:
            top = max(place.words.values(), default=0.0)
            for word, weight in place.words.items():
                strength = weight / top if top > 0 else 0.0
                parts = [stem(t) for t in tokens(word) if t not in _STOP]
                if strength >= floor and parts and any(p in said for p in parts):
                    hits.append(PlaceHit(robot, place.name, word, round(strength, 3)))
    return hits


def place_support(hits: list[PlaceHit], ctx: PlanningContext) -> dict[str, tuple[float, str]]:
    """Per label: the best (strength x presence) over the hit places, and why."""
    out: dict[str, tuple[float, str]] = {}
    for h in hits:
        seen = ctx.robots[h.robot].knowledge.objects
        for label, obj in seen.items():
            value = h.strength * obj.presence.get(h.place, 0.0)
            if value > out.get(label, (0.0, ""))[0]:
                out[label] = (value, f"'{h.word}' is a word of {h.place} ({h.robot})")
    return out
