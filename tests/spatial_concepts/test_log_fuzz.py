"""Observation logs are read totally: whatever the bytes, sessions or one UsageError line; numbers
are JSON numbers and words hold no control or format characters; `onsite learn` says so in one
line (exit code 2) and shows a long log's progress on stderr."""

from __future__ import annotations

import json
import random
import re
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from helpers import cli_one_line_error, loads_or_one_line, run_main
from onsite.cli import learn
from onsite.errors import UsageError
from onsite.limits import one_line
from onsite.spatial_concepts import Observation, observations, read_observations

VALID = [{"x": 1.5, "y": -2, "words": ["kitchen"], "objects": ["cup"], "features": [0, 1]},
         {"x": 3, "y": 4.25, "utterance": "this is the bath", "features": [0.5, 0.5]},
         {"x": 0, "y": 0, "words": ["پنج\u200cشنبه"], "features": [1.0, 0.0]}]
SAMPLE = "".join(json.dumps(line, ensure_ascii=False) + "\n" for line in VALID).encode()
UNSAFE = {"\x1b[2J": "U+001B", "\x1b]0;title\x07": "U+001B", "a\x00": "U+0000", "\x7f": "U+007F",
          "\x9b2J": "U+009B", "evil\u202etxt": "U+202E", "a\u200eb": "U+200E",
          "a\u2066b": "U+2066", "a\u200bb": "U+200B", "\ufeffa": "U+FEFF", "a\u2028b": "U+2028"}


def _read(path: Path, data: bytes) -> list[Observation] | None:
    path.write_bytes(data)
    out = loads_or_one_line(read_observations, path)
    assert out is None or isinstance(out, list)
    return out


def test_the_sample_reads_with_a_joiner_in_a_word(tmp_path: Path) -> None:
    read = _read(tmp_path / "log.jsonl", SAMPLE)
    assert read is not None and read[2].words == ["پنج\u200cشنبه"]


def test_every_truncation_reads_or_is_one_line(tmp_path: Path) -> None:
    path = tmp_path / "log.jsonl"
    for end in range(len(SAMPLE)):
        _read(path, SAMPLE[:end])


def test_random_and_flipped_bytes_are_one_line(tmp_path: Path) -> None:
    path = tmp_path / "log.jsonl"
    rng = random.Random(2024)
    for _ in range(200):
        _read(path, rng.randbytes(rng.randrange(0, 400)))
        flipped = bytearray(SAMPLE)
        for _ in range(rng.randrange(1, 4)):
            flipped[rng.randrange(len(flipped))] = rng.randrange(256)
        _read(path, bytes(flipped))


@pytest.mark.parametrize("depth", [33, 1_000, 100_000])
def test_deep_nesting_is_one_line(tmp_path: Path, depth: int) -> None:
    deep = "[" * depth + "]" * depth
    assert _read(tmp_path / "log.jsonl", f'{{"x": 0, "y": 0, "words": {deep}}}\n'.encode()) is None


def test_huge_files_and_values_are_one_line(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = tmp_path / "log.jsonl"
    for line in (b'{"x": 1' + b"0" * 5_000 + b', "y": 0}', b'{"x": 0, "y": 1e400}',
                 b'{"x": 0, "y": 0, "features": [1e300]}',
                 b'{"x": 0, "y": 0, "utterance": "' + b"a" * 3_000 + b'"}'):
        assert _read(path, line + b"\n") is None
    monkeypatch.setattr(observations, "MAX_FILE_BYTES", 1_000)
    assert _read(path, SAMPLE * 20) is None


@pytest.mark.parametrize(("value", "got"), [(True, "true"), ("1.0", "a string"), (None, "null"),
                                            ([1], "a list"), (1e6, "1e+06")])
@pytest.mark.parametrize("field", ["x", "y"])
def test_a_position_is_a_finite_json_number(tmp_path: Path, field: str, value: Any,
                                            got: str) -> None:
    path = tmp_path / "log.jsonl"
    path.write_text(json.dumps({"x": 0, "y": 0, field: value}) + "\n")
    with pytest.raises(UsageError, match=rf":1: field '{field}': a position must be a finite "
                                         rf"number .*\(got {re.escape(got)}\)$"):
        read_observations(path)


@pytest.mark.parametrize("features", [[True], ["0.5"], [None]])
def test_features_are_numbers(tmp_path: Path, features: list[Any]) -> None:
    assert _read(tmp_path / "log.jsonl", json.dumps({"x": 0, "y": 0, "features": features})
                 .encode()) is None


@pytest.mark.parametrize("text", sorted(UNSAFE))
@pytest.mark.parametrize("field", ["words", "objects", "utterance"])
def test_control_and_format_characters_are_refused_by_name(tmp_path: Path, field: str,
                                                           text: str) -> None:
    path = tmp_path / "log.jsonl"
    value = text if field == "utterance" else ["fine", text]
    path.write_text(json.dumps({"x": 0, "y": 0}) + "\n" + json.dumps({"x": 0, "y": 0, field: value})
                    + "\n")
    with pytest.raises(UsageError, match=rf":2: field '{field}.*' has .*character "
                                         rf"{re.escape(UNSAFE[text])}: remove it$") as caught:
        read_observations(path)
    assert str(caught.value) == one_line(str(caught.value))


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(line=st.integers(0, 2), field=st.sampled_from(["x", "y", "words", "utterance", "objects",
                                                      "features", "extra"]),
       value=st.one_of(st.none(), st.booleans(), st.integers(-2**80, 2**80), st.floats(),
                       st.text(max_size=8), st.lists(st.one_of(st.text(max_size=4),
                                                               st.floats()), max_size=3),
                       st.dictionaries(st.text(max_size=3), st.integers(), max_size=2)))
def test_any_value_in_any_field_reads_or_is_one_line(tmp_path: Path, line: int, field: str,
                                                     value: Any) -> None:
    lines = [dict(v) for v in VALID]
    lines[line][field] = value
    read = _read(tmp_path / "log.jsonl", "\n".join(json.dumps(v) for v in lines).encode())
    assert read is None or all(isinstance(o.x, float) and o.x == o.x for o in read)


def test_one_line_escapes_format_characters() -> None:
    assert one_line("a\u202eb\u200e\u2066\ufeff\x1b[2J\n") == "a\\u202eb\\u200e\\u2066\\ufeff\\x1b[2J\\n"


def test_place_words_with_control_characters_are_one_line(capsys: pytest.CaptureFixture[str],
                                                          tmp_path: Path) -> None:
    (tmp_path / "log.jsonl").write_bytes(SAMPLE)
    line = cli_one_line_error(capsys, "learn", "--observations", str(tmp_path / "log.jsonl"),
                              "--robot", "r", "--place-words", "kitchen,ab\x1b[2J")
    assert "--place-words: word 'ab\\x1b[2J' has control character U+001B" in line


def test_a_long_log_says_how_far_learning_is(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                             capsys: pytest.CaptureFixture[str]) -> None:
    sessions = [Observation(x=float(n % 3), y=0.0, words=[f"w{n % 3}"]) for n in range(30)]
    observations.write_observations(sessions, tmp_path / "log.jsonl")
    monkeypatch.setattr(learn, "STAGE_EVERY", 10)
    assert run_main(monkeypatch, "learn", "--observations", str(tmp_path / "log.jsonl"),
                    "--robot", "r", "--json") == 0
    err = capsys.readouterr().err
    assert "learning: 10 of 30 sessions" in err and "learning: 20 of 30 sessions" in err
    assert "learned 30 sessions online in" in err and "refining over the whole log" in err


def test_the_command_exits_2_with_one_line_and_no_traceback(tmp_path: Path) -> None:
    log = tmp_path / "log.jsonl"
    log.write_text('{"x": 0, "y": 0, "words": ["ab\\u001b[2J"]}\n')
    done = subprocess.run([sys.executable, "-m", "onsite", "learn", "--observations", str(log),
                           "--robot", "r"], capture_output=True, text=True, timeout=120,
                          cwd=tmp_path, check=False)
    err = done.stderr.strip().splitlines()
    assert done.returncode == 2 and len(err) == 1 and "Traceback" not in done.stderr
    assert "\x1b" not in done.stderr and "U+001B: remove it" in err[0]
