"""Observation logs that must be refused with one line: encodings, depth, sizes, positions."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from onsite.errors import UsageError
from onsite.knowledge import COORDINATE_LIMIT
from onsite.spatial_concepts import Observation, learn_robot, observations, read_observations


def _error(path: Path) -> str:
    with pytest.raises(UsageError) as err:
        read_observations(path)
    message = str(err.value)
    assert "\n" not in message and message.startswith(str(path))
    return message


@pytest.mark.parametrize(
    ("content", "expected"),
    [
        (b'{"x": 1, "y": 2, "words": ["k\xffche"]}\n', "not UTF-8 text"),
        (b"[" * 100_000 + b"\n", ":1: JSON nested too deeply"),
        (b'{"x": ' + b"1" * 5000 + b', "y": 0}\n', ":1: not valid JSON"),
        (b'{"x": 1e308, "y": 0}\n', ":1: field 'x': a position must be a finite number"),
        (b'{"x": 0, "y": -1e400}\n', ":1: field 'y': a position must be a finite number"),
        (b'{"x": 0, "y": 0, "words": ["\\ud800"]}\n', ":1: field 'words.0'"),
        (b'{"x": 0, "y": 0, "words": [""]}\n', ":1: field 'words.0'"),
        (b'{"x": 0, "y": 0, "features": [NaN]}\n', ":1: field 'features.0'"),
    ],
)
def test_bad_logs_are_one_line(tmp_path: Path, content: bytes, expected: str) -> None:
    path = tmp_path / "log.jsonl"
    path.write_bytes(content)
    assert expected in _error(path)


def test_limits_name_the_limit(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = tmp_path / "log.jsonl"
    lines = [json.dumps({"x": n, "y": 0, "words": [f"w{n}"], "objects": [f"o{n}"]})
             for n in range(5)]
    path.write_text("\n".join(lines))
    monkeypatch.setattr(observations, "MAX_VOCABULARY", 4)
    assert "5 distinct words; the limit is 4" in _error(path)
    monkeypatch.setattr(observations, "MAX_SESSIONS", 3)
    assert "5 sessions; the limit is 3" in _error(path)
    monkeypatch.setattr(observations, "MAX_FILE_BYTES", 10)
    assert "bytes; the limit is 10" in _error(path)
    path.write_text(json.dumps({"x": 0, "y": 0, "words": ["a"] * 1001}))
    monkeypatch.setattr(observations, "MAX_FILE_BYTES", 10**6)
    assert "at most 1000 items" in _error(path)


def test_a_line_separator_inside_a_string_does_not_split_the_line(tmp_path: Path) -> None:
    path = tmp_path / "log.jsonl"
    path.write_text('{"x": 0, "y": 0, "words": ["a\u2028b"]}\n{"x": 1, "y": 1}\n',
                    encoding="utf-8")
    assert ":1: field 'words.0': word 'a\\u2028b' has line separator character U+2028" in _error(path)


def test_learned_knowledge_from_extreme_positions_is_strict_json() -> None:
    far = COORDINATE_LIMIT
    obs = [Observation(x=far * (n % 2), y=-far, words=["a" if n % 2 else "b"]) for n in range(20)]
    k = learn_robot("r", obs, seed=0)
    text = k.to_json()
    assert "NaN" not in text and "Infinity" not in text and "null" not in text
    assert json.loads(text)["places"][0]["mean"] is not None
