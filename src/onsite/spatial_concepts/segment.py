"""Sentences in, words out: segmenting the utterance a session heard into words.

- Text with spaces is taken as segmented (English, or Japanese a recogniser already
  segmented, "ここ が げんかん"): its words are the runs of letters and digits, case-folded.
- Japanese without spaces ("ここが台所です") is segmented with janome, a pure-Python
  morphological analyser that ships its dictionary (IPADIC; the ``ja`` extra, 200 MB
  installed). Kanji and katakana names come out whole; a name spelled in hiragana only that
  the dictionary does not know may be cut.
- Anything else is one word per run of letters and digits.
- A log is segmented as a whole: when its utterances come with spaces between their words (a
  recogniser's output, or words written into a bag), an utterance without a space is one word
  already ("かいぎしつ"), never cut again (``segment_all``).
- Text is read in Unicode's composed form (NFC): a kana written with a combining sound mark
  (``へ`` + U+3099) is the one letter ``べ``, not a cut.

Punctuation is dropped. Which of the words name places is learned (``informative``), not
decided here: no stop-word list.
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
JAPANESE = re.compile(r"[\u3040-\u30ff\u3400-\u4dbf\u4e00-\u9fff\uff66-\uff9f]")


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
    if JAPANESE.search(text) and not segmented and not _spaced(text):
        words = [w for w in _tokenizer().tokenize(text, wakati=True) if WORD.fullmatch(w)]
    else:
        words = WORD.findall(text.casefold())
    return [w[:MAX_NAME] for w in words]


@lru_cache(maxsize=1)
def _tokenizer() -> Tokenizer:
    """One janome tokenizer per process (loading its dictionary takes a moment)."""
    require("janome", "ja", "segmenting Japanese without spaces")
    from janome.tokenizer import Tokenizer

    return Tokenizer(wakati=True)
