"""A robot process's own knowledge: its part alone, from a set, a file, or its own visits.

A knowledge file or folder may hold this robot's knowledge only (or more; only its entry is
kept). ``learned`` learns from this robot's own simulated visits, never from another robot's.
"""

from __future__ import annotations

import json
import logging
import re
from pathlib import Path
from typing import TYPE_CHECKING

from onsite import files
from onsite.errors import UsageError
from onsite.knowledge import RobotKnowledge
from onsite.scenario import Scenario

if TYPE_CHECKING:
    from onsite.spatial_concepts import SpatialConceptConfig

log = logging.getLogger(__name__)


def own_knowledge(spec: str, sc: Scenario | None, robot: str, seed: int = 0) -> RobotKnowledge:
    """``robot``'s knowledge from ``spec`` (``learned[:N]``, ``paper_tables`` or a path); with
    no scenario (a robot defined by its own knowledge), a path only, its places its own."""
    from onsite.knowledge_sets import _check_places, paper_tables

    name, _, arg = spec.partition(":")
    if sc is None and name in ("learned", "paper_tables") and not Path(spec).exists():
        raise UsageError(f"knowledge {spec!r} is made from a scenario: give this robot its own "
                         "knowledge file", param="knowledge")
    if name == "learned":
        assert sc is not None
        if arg and not (re.fullmatch(r"[0-9]{1,9}", arg) and int(arg) > 0):
            raise UsageError(f"bad knowledge 'learned:{arg}': use learned:N with N visits per room,"
                             " N >= 1", param="knowledge")
        return learn_own(sc, robot, seed=seed, visits=int(arg) if arg else None)
    if name == "paper_tables" and not arg:
        knowledge = paper_tables()
    elif Path(spec).exists():
        from onsite.knowledge import load_knowledge_path

        knowledge = load_knowledge_path(Path(spec))
    else:
        raise UsageError(f"unknown knowledge {spec!r}: use learned, learned:VISITS, paper_tables, "
                         "or a knowledge JSON file or folder", param="knowledge")
    if robot not in knowledge:
        held = ", ".join(knowledge) or "none"
        raise UsageError(f"knowledge {spec!r} has no entry for robot {robot} (it holds: {held})",
                         param="knowledge")
    if sc is not None:
        _check_places(spec, knowledge[robot], sc)
    return knowledge[robot]


def learn_own(sc: Scenario, robot: str, seed: int = 0, visits: int | None = None) -> RobotKnowledge:
    """What ``robot`` learns from its own simulated visits (the same as in a whole-scenario run),
    cached on disk for this robot alone."""
    from onsite.spatial_concepts import SpatialConceptConfig, generate_sessions
    from onsite.spatial_concepts.learn_knowledge import learn

    config = SpatialConceptConfig()
    path, key = _cache(sc, robot, seed, visits, config)
    cached = _read(path, key, robot)
    if cached is not None:
        return cached
    learned = learn(robot, generate_sessions(sc, robot, seed=seed, visits=visits),
                    place_words=sc.zone_of(robot).rooms, config=config, seed=seed).knowledge
    order = [o for o in sc.objects if o in learned.objects]
    own = learned.model_copy(update={"objects": {o: learned.objects[o] for o in order}})
    if path is not None:
        try:
            files.write_atomic(path, json.dumps({"key": key, "knowledge": own.model_dump(mode="json")}),
                               "knowledge cache")
        except UsageError as err:
            log.warning("could not write the knowledge cache %s (%s)", path, err)
    return own


def _cache(sc: Scenario, robot: str, seed: int, visits: int | None,
           config: SpatialConceptConfig) -> tuple[Path | None, str]:
    """This robot's cache file (None without a cache folder) and the key its content needs."""
    from onsite.cache_dirs import cache_dir
    from onsite.knowledge import file_stem
    from onsite.spatial_concepts.knowledge_cache import cache_key

    key = f"{cache_key(sc, seed, visits, config)}/{robot}"
    try:
        folder = cache_dir("knowledge")
    except OSError:
        return None, key
    return folder / f"{file_stem(sc.name, limit=40)}-{file_stem(robot, limit=40)}-{key[:20]}.json", key


def _read(path: Path | None, key: str, robot: str) -> RobotKnowledge | None:
    """The cached knowledge if present, of the same key and valid; else None."""
    if path is None or not path.is_file():
        return None
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
        if data.get("key") != key:
            return None
        found = RobotKnowledge.model_validate(data["knowledge"])
        return found if found.robot == robot else None
    except (OSError, ValueError, KeyError, TypeError) as err:
        log.warning("ignoring the knowledge cache %s (%s)", path, err)
        return None
