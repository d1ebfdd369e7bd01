from __future__ import annotations

from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from onsite.errors import UsageError
from onsite.spatial_concepts import Observation, read_observations, write_observations

label = st.text("abcdefghij_", min_size=1, max_size=8)
observation = st.builds(
    Observation,
    x=st.floats(-1e4, 1e4), y=st.floats(-1e4, 1e4),
    words=st.lists(label, max_size=4), objects=st.lists(label, max_size=4),
)


@settings(max_examples=30, deadline=None)
@given(st.lists(observation, min_size=1, max_size=5))
def test_round_trip(tmp_path_factory: pytest.TempPathFactory, items: list[Observation]) -> None:
    path = tmp_path_factory.mktemp("obs") / "log.jsonl"
    write_observations(items, path)
    assert read_observations(path) == items


def test_blank_lines_are_skipped_and_features_kept(tmp_path: Path) -> None:
    path = tmp_path / "log.jsonl"
    path.write_text('{"x": 1, "y": 2, "words": ["kitchen"], "features": [0.5, 0.5]}\n\n'
                    '{"x": 3, "y": 4, "objects": ["apple"], "features": [1, 0]}\n')
    obs = read_observations(path)
    assert [o.x for o in obs] == [1.0, 3.0] and obs[1].features == [1.0, 0.0]


@pytest.mark.parametrize(
    ("text", "expected"),
    [
        ('{"x": 1, "y": 2}\nnot json\n', ":2: not valid JSON"),
        ('{"y": 2, "words": []}\n', ":1: missing field 'x'"),
        ('{"x": 1, "y": 2, "colour": "red"}\n', ":1: unknown field 'colour'"),
        ('{"x": 1, "y": 2}\n[1, 2]\n', ":2: expected a JSON object"),
        ('{"x": "left", "y": 2}\n', ":1: field 'x'"),
        ('{"x": 1, "y": 2, "features": [1]}\n{"x": 1, "y": 2}\n', ":2: 'features' has length"),
        ('{"x": 1, "y": 2, "features": [-1]}\n', ":1: 'features' is a histogram"),
        ("\n\n", ": no observations"),
    ],
)
def test_bad_files_name_the_file_and_line(tmp_path: Path, text: str, expected: str) -> None:
    path = tmp_path / "log.jsonl"
    path.write_text(text)
    with pytest.raises(UsageError) as err:
        read_observations(path)
    message = str(err.value)
    assert message.startswith(f"{path}{expected}") and "\n" not in message


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(UsageError, match=r"cannot read the observations file \(No such file"):
        read_observations(tmp_path / "nope.jsonl")
