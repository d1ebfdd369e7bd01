"""Whether a request asks for a particular thing, and which: "bring me my laptop" -> ["laptop"].

No language model here: plain word cues. A request names a thing when the robot is asked to
fetch it ("bring me my laptop", "could you fetch the charger", "can I have my wallet",
"would you mind getting the keys"), or when the user owns or points at one ("I need my
glasses", "pick up my jacket", "have you seen my keys", "where did I leave my wallet"). A
category word ("bring me a snack") is not a particular thing: ``is_category`` tells it apart,
so inference may choose among the objects it covers.
"""

from __future__ import annotations

import re

from onsite.planning.decompose.lexicon import stem, tokens

FETCH_VERBS = frozenset({"find", "bring", "fetch", "grab", "get", "give", "hand", "pass",
                         "locate", "retrieve", "deliver", "finding", "bringing", "fetching",
                         "grabbing", "getting", "giving", "handing", "passing", "locating",
                         "retrieving", "delivering"})
SKIP = frozenset({"me", "us", "him", "her", "them", "my", "the", "a", "an", "some", "any", "our",
                  "your", "his", "their", "this", "that", "these", "those", "please", "quickly",
                  "over", "for", "kindly", "one", "of", "back", "also", "both", "either", "just"})
GENERIC = frozenset({"something", "anything", "everything", "nothing", "stuff", "thing", "things",
                     "what", "whatever", "ready", "it", "all", "help", "rid", "going", "out", "up",
                     "together", "dressed", "started", "here", "there", "which", "whichever",
                     "ever", "more", "few", "lot", "lots", "to", "is", "are", "in", "on", "and",
                     "so", "because", "from", "with", "at", "by", "now", "too", "as", "if", "or"})
# States one is got into, not things ("get me comfy", "the table set"): a goal, no thing.
_STATES = frozenset({"comfy", "cosy", "cozy", "comfortable", "warm", "cool", "dry", "clean",
                     "home", "set", "better", "well", "ready", "done", "tidy", "laid"})
# Words that end a named phrase: the clause goes on about it ("the hammer I used", "where my
# wallet went", "my glasses anywhere").
_ENDS = frozenset({"i", "we", "you", "he", "she", "they", "who", "went", "gone", "go", "goes",
                   "was", "were", "be", "been", "has", "have", "had", "anywhere", "somewhere",
                   "everywhere"})
# Words before a fetch verb that address the robot ("could you bring", "would you mind getting").
_ASKING = frozenset({"you", "please", "and", "then", "also", "just", "go", "kindly", "now", "robot",
                     "mind"})
# Determiners of a particular thing: "take my laptop" names one, "take a bath" does not.
PARTICULAR = frozenset({"my", "the", "our", "your", "his", "her", "their"})
# Verbs that name a thing only before a particular determiner, and what may come between.
_POINTING = frozenset({"take", "carry", "show", "pick", "look", "looking", "search", "searching",
                       "seen"})
_WANTING = frozenset({"want", "need", "like"})
_BETWEEN = frozenset({"up", "for", "me", "us", "out", "around"})
_WHERE_BETWEEN = frozenset({"did", "do", "does", "have", "i", "you", "we", "leave", "left", "put",
                            "keep", "kept", "s"})
# Head nouns of a kind of thing rather than one thing ("a snack", "cleaning supplies"), as stems.
CATEGORIES = frozenset({
    "food", "snack", "drink", "beverage", "refreshment", "treat", "dessert", "sweet", "fruit",
    "vegetable", "veggie", "meal", "breakfast", "lunch", "dinner", "supper", "bite", "grocery",
    "toy", "game", "tool", "clothe", "clothing", "utensil", "supply", "gear", "equipment",
    "essential", "necessity", "item", "object", "entertainment", "nibble", "munchie",
})


def asked_for(instruction: str) -> list[str]:
    """The words of the thing a request names ("bring me my laptop" -> ["laptop"]), if any.

    Empty when the request names no particular thing ("get me something to drink", "get ready").
    """
    return next(iter(named_phrases(instruction)), [])


def named_phrases(instruction: str) -> list[list[str]]:
    """Every thing a request names, lists included ("bring me an apple and my laptop" ->
    [["apple"], ["laptop"]]), in order."""
    out: list[list[str]] = []
    for clause in _clauses(instruction):
        words = tokens(clause)
        i = 0
        while i < len(words):
            start = _cue(words, i)
            if start is None:
                i += 1
                continue
            j = start
            while True:
                phrase, j = _phrase(words, j)
                out.extend([phrase] if phrase else [])
                if j >= len(words) or words[j] not in {"and", "or"}:
                    break
                j += 1
            i = max(j, i + 1)
    return out


def is_category(named: list[str]) -> bool:
    """Whether a named phrase is a kind of thing ("snack", "cleaning supplies"), by its head."""
    return bool(named) and stem(named[-1]) in CATEGORIES


def _clauses(text: str) -> list[str]:
    """The request cut at punctuation (each clause asks on its own)."""
    return re.split(r"[.?!,;:]", text)


def _cue(words: list[str], i: int) -> int | None:
    """Where the named phrase starts when the word at ``i`` asks for a thing, else None."""
    w, before = words[i], words[max(0, i - 2):i]
    if w in FETCH_VERBS and (_addressed(before) or _may_i(before)):
        return i + 1
    if w == "have" and _may_i(before):
        return i + 1
    if w == "where":
        return _after_where(words, i + 1)
    if w in _POINTING and (w != "seen" or before[-1:] == ["you"]):
        return _particular(words, i + 1, PARTICULAR)
    if w in _WANTING:
        return _particular(words, i + 1, PARTICULAR)
    return None


def _addressed(before: list[str]) -> bool:
    """Whether a fetch verb asks the robot ("bring ...", "could you bring", "I'd like you to
    bring") rather than tells what the user does ("I need to find my way")."""
    return not before or before[-1] in _ASKING or before == ["you", "to"]


def _may_i(before: list[str]) -> bool:
    """'can I', 'could we', 'do you' before a verb: asking to be given something."""
    return len(before) == 2 and before[0] in {"can", "could", "may", "do"} and \
        before[1] in {"i", "we", "you"}


def _particular(words: list[str], j: int, determiners: frozenset[str]) -> int | None:
    """``j`` past the words that may come between, when a particular determiner follows."""
    while j < len(words) and words[j] in _BETWEEN:
        j += 1
    return j if j < len(words) and words[j] in determiners else None


def _after_where(words: list[str], j: int) -> int | None:
    """'where is X', or 'where did I leave my X' / 'where the X is'."""
    if j < len(words) and words[j] in {"is", "are"}:
        return j + 1
    while j < len(words) and words[j] in _WHERE_BETWEEN:
        j += 1
    return j if j < len(words) and words[j] in PARTICULAR else None


def _phrase(words: list[str], j: int) -> tuple[list[str], int]:
    """The noun phrase from ``j`` and where it ends: determiners skipped, up to a generic or
    function word; none when a state follows it ("I'd like the table set": a goal)."""
    while j < len(words) and words[j] in SKIP:
        j += 1
    phrase: list[str] = []
    ends = GENERIC | SKIP | FETCH_VERBS | _ENDS
    while j < len(words) and words[j] not in ends and not _state(words[j]):
        phrase.append(words[j])
        j += 1
    return ([] if j < len(words) and _state(words[j]) else phrase), j


def _state(word: str) -> bool:
    """A word that says how something should end up ("set", "ready", "tidied", "on")."""
    return word in _STATES or (len(word) > 4 and word.endswith("ed"))

