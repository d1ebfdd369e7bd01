"""Calibration baseline tables: each continuation's mean and spread of score over a prompt set.

A table is named for people by model and prompt set (``smollm2-135m-instruct-q4_1.neutral-you-
need-the.json``) and found by what it records inside: its key (the model's identity, with the
GGUF file's sha256, and the prompts), the model's identity and the prompts' fingerprint, all
checked before a table is used. Tables for the embedded model ship in ``language/baselines/``
(built with ``benchmarks/build_spreads.py``).
"""

from __future__ import annotations

import importlib.resources
import json
import logging
import re
import statistics
from collections.abc import Sequence
from functools import cache
from importlib.resources.abc import Traversable
from pathlib import Path

from onsite import files
from onsite.core.documents import JsonObject
from onsite.language.response_cache import cache_key
from onsite.language.types import Message

log = logging.getLogger(__name__)
Spread = tuple[float, float]
TABLES = "baselines"


def set_key(identity: str, prompts: list[list[Message]]) -> str:
    """The key of one model's baseline over one set of prompts."""
    return cache_key({"model": identity, "kind": "spread", "prompts": prompts})


def prompts_fingerprint(prompts: list[list[Message]]) -> str:
    """The sha256 of a prompt set alone (recorded in a table, checked when it is read)."""
    return cache_key({"prompts": prompts})


def spread_of(values: Sequence[float]) -> Spread:
    """The mean and population standard deviation of one continuation's scores."""
    return statistics.fmean(values), statistics.pstdev(values)


def spread_from_entry(entry: JsonObject) -> Spread | None:
    """A cached baseline, or None if the entry is not one."""
    value = entry.get("spread")
    if not isinstance(value, list) or len(value) != 2:
        return None
    ok = all(isinstance(v, int | float) and not isinstance(v, bool) for v in value)
    return (float(value[0]), float(value[1])) if ok else None


def table_name(model: str, prompt_set: str) -> str:
    """The readable file name of the table of ``model`` over ``prompt_set``."""
    return f"{_slug(model.removeprefix('local:').removesuffix('.gguf'))}.{_slug(prompt_set)}.json"


def _slug(text: str) -> str:
    """Lower-case words joined by '-' (a file-name part)."""
    return re.sub(r"[^a-z0-9_]+", "-", text.lower()).strip("-") or "unnamed"


@cache
def shipped_tables() -> dict[str, Traversable]:
    """The tables shipped with onsite, by the key each records (read once)."""
    found: dict[str, Traversable] = {}
    folder = importlib.resources.files("onsite.language") / TABLES
    for source in sorted(folder.iterdir(), key=lambda s: s.name) if folder.is_dir() else []:
        key = _load(source).get("key") if source.name.endswith(".json") else None
        if isinstance(key, str):
            found[key] = source
    return found


@cache
def shipped(identity: str, prompts_sha256: str, key: str) -> dict[str, Spread]:
    """The baselines shipped with onsite for ``key`` (empty when none are)."""
    source = shipped_tables().get(key)
    return {} if source is None else read_table(source, key, identity, prompts_sha256)


def read_table(source: Traversable, key: str, identity: str | None = None,
               prompts_sha256: str | None = None) -> dict[str, Spread]:
    """The baselines of a table for ``key`` (empty when unreadable, or recorded for another
    key, model or prompt set)."""
    data = _load(source)
    checks = {"key": key, "model": identity, "prompts": prompts_sha256}
    wrong = [field for field, want in checks.items() if want is not None and data.get(field) != want]
    if wrong:
        if data:
            log.warning("ignoring the baseline table %s: its %s is not this model's and prompts'",
                        source.name, " and ".join(wrong))
        return {}
    table = data.get("spreads")
    spreads = {c: spread_from_entry({"spread": v})
               for c, v in (table.items() if isinstance(table, dict) else [])}
    return {c: s for c, s in spreads.items() if s is not None}


def _load(source: Traversable) -> JsonObject:
    """A table file's JSON object (empty when unreadable or not an object)."""
    try:
        data = json.loads(source.read_text(encoding="utf-8"))
    except (OSError, ValueError):
        return {}
    return data if isinstance(data, dict) else {}


def write_table(folder: Path, name: str, key: str, about: JsonObject,
                spreads: dict[str, Spread]) -> Path:
    """Write (or extend) the table ``name`` for ``key`` in ``folder``; its path."""
    path = folder / name
    old = _load(path) if path.is_file() else {}
    known: JsonObject = dict(old.get("spreads", {})) if old.get("key") == key else {}
    known.update({c: [round(m, 6), round(s, 6)] for c, (m, s) in spreads.items()})
    data = {"key": key, **about, "spreads": dict(sorted(known.items()))}
    return files.write_atomic(path, json.dumps(data, indent=0, ensure_ascii=False) + "\n",
                              "baseline table")
