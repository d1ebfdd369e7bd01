"""Words of a request against what the robots know: place words, label words, asked-for things.

No language model here: plain word matching with a light stemmer. ``asked_for`` (from
``asking``) finds the thing a request asks for ("bring me my laptop"); ``place_hits`` finds the
places whose learned words the request uses ("a bath" -> the bathroom); ``label_words`` splits
labels and aliases into words ("toy" is a word of car_toy).
"""

from __future__ import annotations

from dataclasses import dataclass

from onsite.context import PlanningContext
from onsite.planning.decompose.asking import GENERIC, SKIP, asked_for, is_category, named_phrases
from onsite.planning.decompose.lexicon import stem, tokens

_STOP = GENERIC | SKIP | frozenset({"i", "i'm", "im", "you", "we", "be", "am", "was", "do", "want",
                                     "need", "like", "would", "could", "can", "let", "make", "very",
                                     "just", "after", "before", "while", "when", "not", "no", "m",
                                     "d", "s", "ll", "t", "ve", "re", "room", "place", "area"})


def content_stems(text: str) -> list[str]:
    """The stems of the words of ``text`` that carry meaning (no function or filler words)."""
    return [stem(w) for w in tokens(text) if w not in _STOP and len(w) > 1]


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


def labels_fitting(named: list[str], ctx: PlanningContext) -> list[str] | None:
    """The labels a named phrase fits by their words ("toy" -> the toys); every label for a kind
    of thing no label names ("snack"); None when no robot knows the thing ("laptop")."""
    said = {stem(w) for w in named}
    related = [lb for lb, words in label_words(ctx).items() if words & said]
    if related:
        return related
    return list(ctx.labels) if is_category(named) else None


def unresolved_things(instruction: str, ctx: PlanningContext) -> list[str]:
    """The things a request names that no robot knows ("bring me an apple and my laptop" ->
    ["laptop"])."""
    return [" ".join(p) for p in named_phrases(instruction) if labels_fitting(p, ctx) is None]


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


__all__ = ["asked_for", "content_stems", "forms_of", "label_forms", "label_words", "labels_fitting",
           "place_hits", "place_support", "stem", "unresolved_things"]
