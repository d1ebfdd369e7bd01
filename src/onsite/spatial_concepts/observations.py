"""Observations (one learning session each) and their JSONL file format."""

from __future__ import annotations

import json
from collections.abc import Iterable
from pathlib import Path

from pydantic import BaseModel, ConfigDict, Field, FiniteFloat, ValidationError

from onsite.errors import UsageError

FIELDS = ("x", "y", "words", "objects", "features")


class Observation(BaseModel):
    """One session: position (metres), place words heard, object labels detected, features."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    x: FiniteFloat
    y: FiniteFloat
    words: list[str] = Field(default_factory=list)
    objects: list[str] = Field(default_factory=list)
    features: list[FiniteFloat] | None = None

    def to_json(self) -> str:
        """One JSONL line (no ``features`` key when there are none)."""
        return self.model_dump_json(exclude_none=True)


def write_observations(observations: Iterable[Observation], path: Path) -> None:
    """Write observations as JSONL, one session per line."""
    path.write_text("".join(o.to_json() + "\n" for o in observations))


def read_observations(path: Path) -> list[Observation]:
    """Read a JSONL observation file; a bad line raises UsageError naming file and line."""
    try:
        text = Path(path).read_text()
    except FileNotFoundError as err:
        raise UsageError(f"{path}: no such observations file") from err
    except (OSError, UnicodeDecodeError) as err:
        raise UsageError(f"{path}: cannot read observations ({err})") from err
    lines = [(n, line) for n, line in enumerate(text.splitlines(), 1) if line.strip()]
    if not lines:
        raise UsageError(
            f"{path}: no observations; write one JSON object per line with x, y, words, objects"
        )
    out = [_parse(line, path, n) for n, line in lines]
    _check_features(out, [n for n, _ in lines], path)
    return out


def _parse(line: str, path: Path, lineno: int) -> Observation:
    """Parse one line into an Observation, or raise a one-line UsageError."""
    where = f"{path}:{lineno}"
    try:
        raw = json.loads(line)
    except json.JSONDecodeError as err:
        raise UsageError(f"{where}: not valid JSON ({err.msg} at column {err.colno})") from err
    if not isinstance(raw, dict):
        raise UsageError(f'{where}: expected a JSON object like {{"x": 1.0, "y": 2.0}}')
    try:
        return Observation.model_validate(raw)
    except ValidationError as err:
        raise UsageError(f"{where}: {_explain(err)}") from err


def _explain(err: ValidationError) -> str:
    """The first validation problem, phrased with what to do."""
    first = err.errors()[0]
    field = ".".join(str(p) for p in first["loc"])
    if first["type"] == "missing":
        return f"missing field {field!r}; every line needs a position x, y in metres"
    if first["type"] == "extra_forbidden":
        return f"unknown field {field!r}; allowed fields are {', '.join(FIELDS)}"
    return f"field {field!r}: {first['msg']}"


def _check_features(observations: list[Observation], linenos: list[int], path: Path) -> None:
    """Feature histograms: non-negative, one length, given on every line or on none."""
    first = observations[0].features
    want = None if first is None else len(first)
    for obs, n in zip(observations, linenos, strict=True):
        got = None if obs.features is None else len(obs.features)
        if got != want:
            raise UsageError(
                f"{path}:{n}: 'features' has length {got}, line {linenos[0]} has {want}; "
                f"give histograms of one length on every line, or leave them out everywhere"
            )
        if obs.features is not None and min(obs.features, default=0.0) < 0:
            raise UsageError(f"{path}:{n}: 'features' is a histogram: values must be >= 0")
