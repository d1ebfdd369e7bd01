"""Calibration baselines: each continuation's mean and spread of score over a set of prompts.

A baseline depends only on the model, the prompts and the continuation, never on the other
continuations scored beside it, so it is kept per continuation: in memory, in the response
cache (one entry per continuation) and in tables shipped with onsite for the embedded model
(``language/baselines/*.json``, built with ``benchmarks/build_spreads.py``). A continuation
already known costs nothing; a new one costs only its own scoring.
"""

from __future__ import annotations

import importlib.resources
import json
import logging
import statistics
from collections.abc import Sequence
from functools import cache
from importlib.resources.abc import Traversable
from pathlib import Path
from typing import Any

from onsite.language.response_cache import cache_key
from onsite.language.types import Message

log = logging.getLogger(__name__)
Spread = tuple[float, float]
TABLES = "baselines"


def set_key(identity: str, prompts: list[list[Message]]) -> str:
    """The key of one model's baseline over one set of prompts."""
    return cache_key({"model": identity, "kind": "spread", "prompts": prompts})


def spread_of(values: Sequence[float]) -> Spread:
    """The mean and population standard deviation of one continuation's scores."""
    return statistics.fmean(values), statistics.pstdev(values)


def spread_from_entry(entry: dict[str, Any]) -> Spread | None:
    """A cached baseline, or None if the entry is not one."""
    value = entry.get("spread")
    if not isinstance(value, list) or len(value) != 2:
        return None
    ok = all(isinstance(v, int | float) and not isinstance(v, bool) for v in value)
    return (float(value[0]), float(value[1])) if ok else None


def table_name(key: str) -> str:
    """The file name of the shipped table for ``key``."""
    return f"{key[:32]}.json"


@cache
def shipped(key: str) -> dict[str, Spread]:
    """The baselines shipped with onsite for ``key`` (empty when none are)."""
    return read_table(importlib.resources.files("onsite.language") / TABLES / table_name(key), key)


def read_table(source: Traversable, key: str) -> dict[str, Spread]:
    """The baselines of a table file for ``key`` (empty when unreadable or for another key)."""
    try:
        data = json.loads(source.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    if not isinstance(data, dict) or data.get("key") != key:
        log.warning("ignoring the baseline table %s: it is not for this model and prompts",
                    source.name)
        return {}
    table = data.get("spreads")
    spreads = {c: spread_from_entry({"spread": v})
               for c, v in (table.items() if isinstance(table, dict) else [])}
    return {c: s for c, s in spreads.items() if s is not None}


def write_table(folder: Path, key: str, about: dict[str, Any], spreads: dict[str, Spread]) -> Path:
    """Write (or extend) the shipped table for ``key`` in ``folder``; its path."""
    path = folder / table_name(key)
    known: dict[str, Any] = {}
    if path.is_file():
        old = json.loads(path.read_text(encoding="utf-8"))
        known = dict(old.get("spreads", {})) if old.get("key") == key else {}
    known.update({c: [round(m, 6), round(s, 6)] for c, (m, s) in spreads.items()})
    data = {"key": key, **about, "spreads": dict(sorted(known.items()))}
    folder.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(data, indent=0, ensure_ascii=False) + "\n", encoding="utf-8")
    return path
