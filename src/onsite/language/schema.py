"""A small JSON-schema checker for model outputs (the subset grammars and pydantic produce)."""

from __future__ import annotations

import json
from typing import Any

from onsite.core.documents import JsonObject
from onsite.errors import UsageError
from onsite.language.errors import ModelResponseError

_TYPES: dict[str, tuple[type, ...]] = {
    "string": (str,),
    "integer": (int,),
    "number": (int, float),
    "boolean": (bool,),
    "object": (dict,),
    "array": (list,),
    "null": (type(None),),
}


def parse_json(text: str, schema: JsonObject) -> Any:
    """Parse ``text`` as JSON and check it against ``schema``; ModelResponseError if it fails."""
    try:
        value = json.loads(text)
    except json.JSONDecodeError as err:
        raise ModelResponseError(
            f"the model's reply is not valid JSON ({err.msg}); raise max_tokens or simplify"
            " the schema",
            text,
        ) from None
    problem = schema_error(value, schema)
    if problem is not None:
        raise ModelResponseError(f"the model's JSON does not match the schema: {problem}", text)
    return value


def schema_error(value: Any, schema: JsonObject, root: JsonObject | None = None) -> str | None:
    """The first way ``value`` breaks ``schema``, or None when it conforms."""
    root = schema if root is None else root
    if "$ref" in schema:
        return schema_error(value, _resolve(schema["$ref"], root), root)
    for check in (_check_type, _check_enum, _check_combinators, _check_object, _check_array,
                  _check_bounds):
        problem = check(value, schema, root)
        if problem is not None:
            return problem
    return None


def _resolve(ref: str, root: JsonObject) -> JsonObject:
    """The sub-schema a local ``#/...`` reference points at."""
    node: Any = root
    for part in ref.removeprefix("#/").split("/") if ref != "#" else []:
        if not isinstance(node, dict) or part not in node:
            raise UsageError(f"unresolvable $ref {ref!r} in schema")
        node = node[part]
    if not isinstance(node, dict):
        raise UsageError(f"$ref {ref!r} does not point at a schema")
    return node


def _is_type(value: Any, name: str) -> bool:
    """Whether ``value`` has JSON type ``name`` (booleans are not numbers)."""
    if isinstance(value, bool) and name in ("integer", "number"):
        return False
    if name == "integer" and isinstance(value, float):
        return value.is_integer()
    return isinstance(value, _TYPES.get(name, (object,)))


def _check_type(value: Any, schema: JsonObject, root: JsonObject) -> str | None:
    """The ``type`` keyword."""
    expected = schema.get("type")
    if expected is None:
        return None
    names = expected if isinstance(expected, list) else [expected]
    if any(_is_type(value, name) for name in names):
        return None
    return f"{value!r} is not of type {expected}"


def _check_enum(value: Any, schema: JsonObject, root: JsonObject) -> str | None:
    """The ``enum`` and ``const`` keywords."""
    if "enum" in schema and value not in schema["enum"]:
        return f"{value!r} is not one of {schema['enum']}"
    if "const" in schema and value != schema["const"]:
        return f"{value!r} is not {schema['const']!r}"
    return None


def _check_combinators(value: Any, schema: JsonObject, root: JsonObject) -> str | None:
    """The ``anyOf``/``oneOf``/``allOf`` keywords (oneOf is checked like anyOf)."""
    for key in ("anyOf", "oneOf"):
        options = schema.get(key)
        if options and all(schema_error(value, option, root) for option in options):
            return f"{value!r} matches none of the {key} options"
    for option in schema.get("allOf", []):
        problem = schema_error(value, option, root)
        if problem is not None:
            return problem
    return None


def _check_object(value: Any, schema: JsonObject, root: JsonObject) -> str | None:
    """The ``properties``, ``required`` and ``additionalProperties`` keywords."""
    if not isinstance(value, dict):
        return None
    for key in schema.get("required", []):
        if key not in value:
            return f"missing required property {key!r}"
    properties: JsonObject = schema.get("properties", {})
    extra = schema.get("additionalProperties", True)
    for key, item in value.items():
        if key in properties:
            problem = schema_error(item, properties[key], root)
        elif extra is False:
            problem = f"unexpected property {key!r}"
        else:
            problem = schema_error(item, extra, root) if isinstance(extra, dict) else None
        if problem is not None:
            return f"{key}: {problem}"
    return None


def _check_array(value: Any, schema: JsonObject, root: JsonObject) -> str | None:
    """The ``items``, ``minItems`` and ``maxItems`` keywords."""
    if not isinstance(value, list):
        return None
    if len(value) < schema.get("minItems", 0):
        return f"fewer than {schema['minItems']} items"
    if "maxItems" in schema and len(value) > schema["maxItems"]:
        return f"more than {schema['maxItems']} items"
    items = schema.get("items")
    if isinstance(items, dict):
        for index, item in enumerate(value):
            problem = schema_error(item, items, root)
            if problem is not None:
                return f"[{index}]: {problem}"
    return None


def _check_bounds(value: Any, schema: JsonObject, root: JsonObject) -> str | None:
    """The string-length and numeric-range keywords."""
    if isinstance(value, str):
        if len(value) < schema.get("minLength", 0):
            return f"{value!r} is shorter than {schema['minLength']}"
        if "maxLength" in schema and len(value) > schema["maxLength"]:
            return f"{value!r} is longer than {schema['maxLength']}"
    elif isinstance(value, int | float) and not isinstance(value, bool):
        if "minimum" in schema and value < schema["minimum"]:
            return f"{value!r} is below {schema['minimum']}"
        if "maximum" in schema and value > schema["maximum"]:
            return f"{value!r} is above {schema['maximum']}"
    return None
