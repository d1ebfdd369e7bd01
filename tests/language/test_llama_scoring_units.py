"""Scoring helpers that need no weights: grouping continuations, and the text they follow."""

from __future__ import annotations

import pytest

from onsite.language.llama_scoring import _chunks
from onsite.language.local import scoring_text
from onsite.language.types import Message


def _render(messages: list[Message]) -> str:
    turns = "".join(f"<{m['role']}>{m['content']}</{m['role']}>" for m in messages)
    return turns + "<assistant>"


def test_groups_respect_the_sequence_and_token_limits() -> None:
    options = [[1, 2, 3], [4], [5, 6], [7, 8, 9, 10], [11, 12]]
    groups = _chunks(options, tokens=4, sequences=2)
    assert [i for g in groups for i in g] == [0, 2, 3, 4]  # one-token options need no decode
    for group in groups:
        assert len(group) <= 2 and sum(len(options[i]) - 1 for i in group) <= 4


def test_a_continuation_longer_than_a_batch_is_refused() -> None:
    with pytest.raises(ValueError, match="at most 3 tokens"):
        _chunks([[1, 2, 3, 4, 5]], tokens=3, sequences=8)


def test_a_final_assistant_message_is_continued() -> None:
    asked: list[Message] = [{"role": "user", "content": "Where?"}]
    started: list[Message] = [*asked, {"role": "assistant", "content": "In the"}]
    assert scoring_text(_render, started) == "<user>Where?</user><assistant>In the"
    assert scoring_text(_render, asked) == "<user>Where?</user><assistant>"
