"""The on-disk cache of learned knowledge, keyed by everything the result depends on.

Key = sha256 of (format version, the scenario's content, seed, visits, config). A file is
used only if it parses, carries the same key and format, and holds valid knowledge for
exactly the scenario's robots; anything else is rebuilt and overwritten atomically.
"""

from __future__ import annotations

import hashlib
import json
import logging
from collections.abc import Callable
from pathlib import Path

from pydantic import ValidationError

from onsite import files
from onsite.cache_dirs import cache_dir
from onsite.core.documents import JsonObject
from onsite.errors import UsageError
from onsite.knowledge import RobotKnowledge, file_stem
from onsite.scenario import Scenario
from onsite.spatial_concepts.config import SpatialConceptConfig
from onsite.spatial_concepts.learn_knowledge import learn_scenario

log = logging.getLogger(__name__)

FORMAT = 2  # 2: places carry poses


def cache_key(
    scenario: Scenario, seed: int, visits: int | None, config: SpatialConceptConfig
) -> str:
    """The hash of everything learned knowledge depends on."""
    content = {
        "format": FORMAT,
        "scenario": scenario.model_dump(mode="json", exclude={"source"}),
        "seed": seed,
        "visits": visits,
        "config": config.record(),
    }
    return hashlib.sha256(json.dumps(content, sort_keys=True).encode()).hexdigest()


def learned_knowledge(
    scenario: Scenario,
    *,
    seed: int = 0,
    visits: int | None = None,
    use_cache: bool = True,
    progress: Callable[[int, int], None] | None = None,
    config: SpatialConceptConfig | None = None,
) -> dict[str, RobotKnowledge]:
    """Every robot's learned knowledge for (scenario, seed, visits, config), cached on disk."""
    cfg = config or SpatialConceptConfig()
    key = cache_key(scenario, seed, visits, cfg)
    path = _cache_path(scenario, key) if use_cache else None
    if path is not None:
        cached = _load(path, key, scenario)
        if cached is not None:
            log.debug("learned knowledge from cache %s", path)
            return cached
    learned = learn_scenario(scenario, seed=seed, visits=visits, config=cfg, progress=progress)
    raw = {r: k.model_dump(mode="json") for r, k in learned.items()}
    if path is not None:
        _store(path, key, raw)
    return {r: RobotKnowledge.model_validate(v) for r, v in raw.items()}  # same as a cache hit


def _cache_path(scenario: Scenario, key: str) -> Path | None:
    """The cache file (its name made safe from the scenario's name); None if no cache folder."""
    try:
        folder = cache_dir("knowledge")
    except OSError as err:
        log.warning("no cache folder (%s); learning without a cache", err)
        return None
    return folder / f"{file_stem(scenario.name, limit=40)}-{key[:20]}.json"


def _load(path: Path, key: str, scenario: Scenario) -> dict[str, RobotKnowledge] | None:
    """The cached knowledge if the file is present, current and valid; else None."""
    if not path.is_file():
        return None
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        if data.get("format") != FORMAT or data.get("key") != key:
            raise ValueError("stale key or format")
        raw = data["knowledge"]
        if set(raw) != set(scenario.robots):
            raise ValueError("robots differ from the scenario's")
        return {r: RobotKnowledge.model_validate(raw[r]) for r in scenario.robots}
    except (OSError, ValueError, KeyError, TypeError, AttributeError, RecursionError,
            ValidationError) as err:
        log.warning("ignoring cache file %s (%s); learning again", path, err)
        return None


def _store(path: Path, key: str, knowledge: JsonObject) -> None:
    """Write the cache file atomically (a temporary file, then a rename); a file that cannot
    be written (a symbolic link, a read-only folder) is skipped with a warning."""
    data = {"format": FORMAT, "key": key, "knowledge": knowledge}
    try:
        files.write_atomic(path, json.dumps(data, allow_nan=False), "knowledge cache")
    except (UsageError, ValueError) as err:
        log.warning("could not write cache file %s (%s)", path, err)
