"""The JSON-schema check applied to every constrained reply."""

from __future__ import annotations

from typing import Any

import pytest
from hypothesis import given
from hypothesis import strategies as st

from onsite.errors import UsageError
from onsite.language import ModelResponseError, parse_json, schema_error

PLAN = {
    "type": "object",
    "properties": {
        "subtasks": {"type": "array", "minItems": 1,
                     "items": {"$ref": "#/$defs/Subtask"}},
        "note": {"type": ["string", "null"]},
    },
    "required": ["subtasks"],
    "additionalProperties": False,
    "$defs": {"Subtask": {"type": "object",
                          "properties": {"object": {"enum": ["apple", "banana"]},
                                         "robot": {"type": "string", "minLength": 1},
                                         "priority": {"type": "integer", "minimum": 0}},
                          "required": ["object", "robot"]}},
}


@pytest.mark.parametrize("value", [
    {"subtasks": [{"object": "apple", "robot": "robot1"}]},
    {"subtasks": [{"object": "banana", "robot": "r", "priority": 2}], "note": None},
])
def test_conforming_values_pass(value: Any) -> None:
    assert schema_error(value, PLAN) is None


@pytest.mark.parametrize(("value", "problem"), [
    ({}, "missing required property 'subtasks'"),
    ({"subtasks": []}, "fewer than 1"),
    ({"subtasks": [{"object": "pear", "robot": "r"}]}, "not one of"),
    ({"subtasks": [{"object": "apple", "robot": ""}]}, "shorter"),
    ({"subtasks": [{"object": "apple", "robot": "r", "priority": -1}]}, "below"),
    ({"subtasks": [{"object": "apple", "robot": "r", "priority": 1.5}]}, "not of type"),
    ({"subtasks": [{"object": "apple", "robot": "r"}], "extra": 1}, "unexpected property"),
    ({"subtasks": [{"object": "apple", "robot": "r"}], "note": 3}, "not of type"),
])
def test_each_violation_is_named(value: Any, problem: str) -> None:
    error = schema_error(value, PLAN)
    assert error is not None and problem in error


def test_booleans_are_not_numbers() -> None:
    assert schema_error(True, {"type": "integer"}) is not None
    assert schema_error(3.0, {"type": "integer"}) is None


def test_any_of_and_const() -> None:
    schema = {"anyOf": [{"const": "none"}, {"type": "integer"}]}
    assert schema_error("none", schema) is None and schema_error(4, schema) is None
    assert schema_error("some", schema) is not None


def test_parse_json_raises_typed_errors() -> None:
    assert parse_json('{"a": 1}', {"type": "object"}) == {"a": 1}
    with pytest.raises(ModelResponseError, match="not valid JSON"):
        parse_json('{"a": ', {"type": "object"})
    with pytest.raises(ModelResponseError, match="does not match"):
        parse_json("[]", {"type": "object"})


def test_a_dangling_ref_is_misuse() -> None:
    with pytest.raises(UsageError, match="unresolvable"):
        schema_error(1, {"$ref": "#/$defs/Nope"})


@given(st.lists(st.sampled_from(["robot1", "robot2", "robot3"]), max_size=5))
def test_enum_arrays_accept_exactly_their_members(robots: list[str]) -> None:
    schema = {"type": "array", "items": {"enum": ["robot1", "robot2"]}}
    assert (schema_error(robots, schema) is None) == ("robot3" not in robots)
