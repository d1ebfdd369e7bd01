"""Sentences in, words out: segmenting the utterance a session heard into words.

One path for every source: a session's ``words`` (a JSONL log) and an utterance's words (a
log's ``utterance``, a bag's words topic) are read the same way, so a bag and a log of one
teaching give the same words.

- Words already separated are never cut again. An utterance with spaces is its words, the runs
  between the spaces ("ここ が げんかん", "this is the kitchen"), as a session's ``words`` are.
  A log is segmented as a whole: when any of its utterances separates words by spaces (a
  recogniser's output, or a bag of words joined by spaces), an utterance without a space is one
  word already ("かいぎしつ").
- Japanese without spaces holding kanji or katakana ("ここが台所です") is segmented with janome,
  a pure-Python morphological analyser that ships its dictionary (IPADIC; the ``ja`` extra,
  200 MB installed). A compound noun stays one word ("会議室", "教員部屋"); a pronoun ("ここ")
  is a word of its own.
- Kana-only text without spaces ("きょういんべや") is one word: the dictionary cuts names
  spelled in hiragana below the word ("き", "ょういんべや"), so a log of one name a session
  keeps its names. A recogniser that writes kana sentences should separate their words.
- Every word is read in Unicode's composed form (NFC: a kana written with a combining sound mark
  is one letter), its case kept, punctuation around it dropped ("kitchen!" is "kitchen"); a
  word of punctuation only is no word.

Which of the words name places is learned (``informative``), not decided here: no stop-word
list.
"""

from __future__ import annotations

import re
import unicodedata
from functools import lru_cache
from typing import TYPE_CHECKING

from onsite.extras import require
from onsite.knowledge import MAX_NAME

if TYPE_CHECKING:
    from janome.tokenizer import Tokenizer

WORD = re.compile(r"\w+")
EDGES = re.compile(r"^\W+|\W+$")
PUNCTUATION = re.compile(r"[^\w\s]+")
JAPANESE = re.compile(r"[\u3040-\u30ff\u3400-\u4dbf\u4e00-\u9fff\uff66-\uff9f]")
KANJI_OR_KATAKANA = re.compile(r"[\u30a1-\u30fa\u3400-\u4dbf\u4e00-\u9fff\uff66-\uff9d]")
NOUN, PREFIX, PRONOUN = "名詞", "接頭詞", "名詞,代名詞"


def word_form(word: str) -> str:
    """A word as every source gives it: composed (NFC), without punctuation around it, at most
    ``MAX_NAME`` characters; empty when it is punctuation only."""
    return EDGES.sub("", unicodedata.normalize("NFC", word))[:MAX_NAME]


def words_of(words: list[str]) -> list[str]:
    """Separated words in their one form (``word_form``), punctuation-only ones dropped."""
    return [w for w in map(word_form, words) if w]


def segment_all(texts: list[str]) -> list[list[str]]:
    """The words of each utterance of one log: spaced words in any utterance make the log
    segmented, so an utterance without a space is a word of its own, not a sentence to cut."""
    spaced = any(_spaced(t) for t in texts)
    return [segment(t, spaced) for t in texts]


def _spaced(text: str) -> bool:
    return any(c.isspace() for c in text.strip())


def segment(text: str, segmented: bool = False) -> list[str]:
    """The words of one utterance, in order (``segmented``: its log separates words already)."""
    text = unicodedata.normalize("NFC", text)
    if segmented or _spaced(text) or not JAPANESE.search(text):
        return words_of(text.split())
    pieces = [p for p in PUNCTUATION.split(text) if p]
    return words_of([w for p in pieces for w in _japanese(p)])


def _japanese(text: str) -> list[str]:
    """One run of Japanese without spaces or punctuation: kana only is one word; with kanji or
    katakana, janome's words, each compound noun joined."""
    if not KANJI_OR_KATAKANA.search(text):
        return [text]
    words: list[str] = []
    joining = False  # the last word is a noun (or a prefix) the next noun extends
    for token in _tokenizer().tokenize(text):
        pos = token.part_of_speech
        noun = pos.startswith(NOUN) and not pos.startswith(PRONOUN)
        if joining and noun:
            words[-1] += token.surface
        else:
            words.append(token.surface)
        joining = noun or pos.startswith(PREFIX)
    return words


@lru_cache(maxsize=1)
def _tokenizer() -> Tokenizer:
    """One janome tokenizer per process (loading its dictionary takes a moment)."""
    require("janome", "ja", "segmenting Japanese without spaces")
    from janome.tokenizer import Tokenizer

    return Tokenizer()
