"""Random bytes and random structures at the scenario and task loaders: a result or one-line UsageError."""

from __future__ import annotations

import copy
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from helpers import loads_or_one_line, tiny_scenario_dict
from onsite.bench.taskio import read_tasks
from onsite.scenario import load_scenario

SETTINGS = settings(max_examples=80, deadline=None,
                    suppress_health_check=[HealthCheck.function_scoped_fixture, HealthCheck.too_slow])
TEXT = st.text(st.characters(codec="utf-8"), max_size=12)
SCALARS = st.one_of(st.none(), st.booleans(), st.integers(-(10**30), 10**30), st.floats(), TEXT,
                    st.sampled_from(["a_hall", "b_bath", "apple", "navigation", "pick", "1F", "r1"]))
VALUES = st.recursive(SCALARS, lambda inner: st.one_of(
    st.lists(inner, max_size=4), st.dictionaries(TEXT, inner, max_size=4)), max_leaves=20)
HOUSE = load_scenario("paper_house")
TASK = st.fixed_dictionaries({"id": TEXT, "type": st.one_of(TEXT, st.sampled_from(
    ["random", "hard", "commonsense", "mixed"])), "instruction": TEXT, "objects": VALUES})


def _paths(node: Any, prefix: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """Every place in a nested structure a value could be replaced."""
    out = [prefix]
    children = node.items() if isinstance(node, dict) else enumerate(node) if isinstance(node, list) else []
    for key, child in children:
        out += _paths(child, (*prefix, key))
    return out


def _replaced(data: Any, path: tuple[Any, ...], value: Any) -> Any:
    if not path:
        return value
    out = copy.deepcopy(data)
    node = out
    for key in path[:-1]:
        node = node[key]
    node[path[-1]] = value
    return out


def _loads_or_one_line(load: Callable[[Path], object], path: Path) -> None:
    loads_or_one_line(load, path)


@SETTINGS
@given(data=st.binary(max_size=400))
def test_random_bytes_as_a_scenario(tmp_path: Path, data: bytes) -> None:
    path = tmp_path / "s.yaml"
    path.write_bytes(data)
    _loads_or_one_line(load_scenario, path)


@SETTINGS
@given(value=VALUES)
def test_random_structures_as_a_scenario(tmp_path: Path, value: Any) -> None:
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(value, allow_unicode=True))
    _loads_or_one_line(load_scenario, path)


@SETTINGS
@given(choice=st.data(), value=VALUES)
def test_a_valid_scenario_with_one_random_part(tmp_path: Path, choice: st.DataObject, value: Any) -> None:
    base = tiny_scenario_dict()
    where = choice.draw(st.sampled_from(_paths(base)))
    path = tmp_path / "s.yaml"
    path.write_text(yaml.safe_dump(_replaced(base, where, value), allow_unicode=True))
    _loads_or_one_line(load_scenario, path)


@SETTINGS
@given(lines=st.lists(st.one_of(st.binary(max_size=60), TASK.map(
    lambda t: json.dumps(t).encode()), VALUES.map(lambda v: json.dumps(v).encode())), max_size=5))
def test_random_task_files(tmp_path: Path, lines: list[bytes]) -> None:
    path = tmp_path / "tasks.jsonl"
    path.write_bytes(b"\n".join(lines))
    _loads_or_one_line(lambda p: read_tasks(p, HOUSE), path)
