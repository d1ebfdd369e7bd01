"""The object lexicon (known labels, their aliases and plural forms, matched in free text) and
decomposition by it: one retrieval subtask per known object the instruction names."""

from __future__ import annotations

import re

from onsite.planning.types import Decomposition, DecompositionStatus, make_subtasks

_WORD = re.compile(r"[a-z0-9]+")


def tokens(text: str) -> list[str]:
    """Lower-case word tokens; underscores, hyphens, punctuation and possessive 's split words."""
    text = re.sub(r"['’]s\b", "", text.lower().replace("_", " "))
    return _WORD.findall(text)


def stem(word: str) -> str:
    """A light English stemmer: plural endings off ("dishes" -> "dish", "berries" -> "berry")."""
    if len(word) > 4 and word.endswith("ies"):
        return word[:-3] + "y"
    if len(word) > 4 and word.endswith(("sses", "shes", "ches", "xes")):
        return word[:-2]
    if len(word) > 3 and word.endswith("s") and not word.endswith("ss"):
        return word[:-1]
    return word


def plural(word: str) -> str:
    """English plural of one word, good enough for object names."""
    if word.endswith(("s", "x", "z", "ch", "sh")):
        return word + "es"
    if word.endswith("y") and word[-2:-1] not in "aeiou":
        return word[:-1] + "ies"
    return word + "s"


class Lexicon:
    """Maps phrases (labels, aliases, plurals) to object labels; longest phrase wins."""

    def __init__(self, labels: dict[str, list[str]]):
        self.labels = labels
        self._phrases: dict[tuple[str, ...], str] = {}
        for label, aliases in labels.items():
            for name in [label, *aliases]:
                words = tokens(name)
                if not words:
                    continue
                self._phrases.setdefault(tuple(words), label)
                self._phrases.setdefault((*words[:-1], plural(words[-1])), label)
        self._longest = max((len(p) for p in self._phrases), default=0)

    def find(self, text: str) -> list[str]:
        """Known labels named in ``text``, in order of first mention, without repeats."""
        words = tokens(text)
        found: list[str] = []
        i = 0
        while i < len(words):
            for n in range(min(self._longest, len(words) - i), 0, -1):
                label = self._phrases.get(tuple(words[i : i + n]))
                if label is not None:
                    if label not in found:
                        found.append(label)
                    i += n
                    break
            else:
                i += 1
        return found

    def resolve(self, name: str) -> str | None:
        """The label a single name (label, alias or plural) stands for, if it is known."""
        return self._phrases.get(tuple(tokens(name)))


def decompose_by_lexicon(instruction: str, lexicon: Lexicon) -> Decomposition:
    """Find every known object named in ``instruction``; say so clearly when there is none."""
    objects = lexicon.find(instruction)
    if not objects:
        known = ", ".join(sorted(lexicon.labels))
        return Decomposition(
            subtasks=[],
            status=DecompositionStatus.NO_KNOWN_OBJECTS,
            notes=[f"the instruction names no known object; known objects: {known}"],
        )
    return Decomposition(subtasks=make_subtasks(objects), status=DecompositionStatus.OK)
