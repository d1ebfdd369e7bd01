"""Property tests: random bytes and random JSON at the knowledge and observation loaders.

Each load either succeeds or raises one UsageError line, never another exception (the
command line's side of this is in tests/spatial_concepts/test_cli.py).
"""

from __future__ import annotations

import json
from collections.abc import Callable
from pathlib import Path

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from helpers import loads_or_one_line
from onsite.knowledge import load_knowledge_file
from onsite.spatial_concepts import read_observations

KEYS = ["robot", "places", "objects", "source", "id", "name", "words", "mean", "covariance",
        "marginal", "presence", "x", "y", "features", "kitchen", "apple"]
scalars = (st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=6)
           | st.sampled_from(KEYS))
structures = st.recursive(
    scalars,
    lambda inner: st.lists(inner, max_size=4)
    | st.dictionaries(st.sampled_from(KEYS) | st.text(max_size=4), inner, max_size=5),
    max_leaves=25,
)
PROPS = settings(max_examples=150, deadline=None,
                 suppress_health_check=[HealthCheck.function_scoped_fixture])


def _loads_or_one_line(load: Callable[[Path], object], path: Path) -> None:
    result = loads_or_one_line(load, path)
    if isinstance(result, dict):  # knowledge: what loaded must write back as strict JSON
        for k in result.values():
            json.loads(k.to_json())


@PROPS
@given(content=st.binary(max_size=200))
def test_random_bytes(tmp_path: Path, content: bytes) -> None:
    path = tmp_path / "in.json"
    path.write_bytes(content)
    _loads_or_one_line(load_knowledge_file, path)
    _loads_or_one_line(read_observations, path)


@PROPS
@given(data=structures)
def test_random_json_knowledge(tmp_path: Path, data: object) -> None:
    path = tmp_path / "k.json"
    path.write_text(json.dumps(data))
    _loads_or_one_line(load_knowledge_file, path)


@PROPS
@given(lines=st.lists(structures, min_size=1, max_size=4))
def test_random_json_observations(tmp_path: Path, lines: list[object]) -> None:
    path = tmp_path / "log.jsonl"
    path.write_text("\n".join(json.dumps(x) for x in lines))
    _loads_or_one_line(read_observations, path)
