"""A JSON document's type: what is read from or written to JSON as it is (schemas, configs,
report rows, page data, a model's parsed reply). A record with a shape of its own is a pydantic
model instead."""

from __future__ import annotations

from typing import Any, TypeAlias

JsonObject: TypeAlias = dict[str, Any]
"""A JSON object: string keys, any JSON value."""
