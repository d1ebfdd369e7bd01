"""Instruction wording for Experiment 1: varied sentences like the paper's GPT-4-written ones.

"Could you please find apple.", "I need you to locate penguin doll.": verbs (find, search
for, locate, look for, bring) and objects named by label or alias, with or without "the".
"""

from __future__ import annotations

import numpy as np

VERBS = ("find", "search for", "locate", "look for", "bring")
TEMPLATES = (
    "Could you please {verb} {objects}.",
    "I need you to {verb} {objects}.",
    "Please {verb} {objects}.",
    "Can you {verb} {objects}?",
    "Would you {verb} {objects} for me?",
    "I want you to {verb} {objects}.",
    "{Verb} {objects}, please.",
)
JOINERS = ("{a} and {b}", "{a} and also {b}", "both {a} and {b}", "{a} as well as {b}")
ARTICLES = ("", "the ")


def _pick(rng: np.random.Generator, options: tuple[str, ...] | list[str]) -> str:
    return str(options[int(rng.integers(len(options)))])


def object_name(label: str, aliases: list[str], rng: np.random.Generator) -> str:
    """The object by its label (underscores as spaces) or one of its aliases, maybe with 'the'."""
    names = list(dict.fromkeys([label.replace("_", " "), *aliases]))
    return _pick(rng, ARTICLES) + _pick(rng, names)


def sentence(names: list[str], rng: np.random.Generator) -> str:
    """One instruction asking for the named objects (one or two of them)."""
    if len(names) == 1:
        objects = names[0]
    elif len(names) == 2:
        objects = _pick(rng, JOINERS).format(a=names[0], b=names[1])
    else:
        objects = ", ".join(names[:-1]) + " and " + names[-1]
    verb = _pick(rng, VERBS)
    if verb == "bring" and rng.random() < 0.5:
        verb = "bring me"
    text = _pick(rng, TEMPLATES).format(verb=verb, Verb=verb.capitalize(), objects=objects)
    return text[0].upper() + text[1:]
