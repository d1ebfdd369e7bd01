"""A robot process's own knowledge: its part alone, from a set, a file, or its own visits.

A knowledge file or folder may hold this robot's knowledge only (or more; only its entry is
kept). ``learned`` learns from this robot's own simulated visits, never from another robot's.
"""

from __future__ import annotations

import re
from pathlib import Path

from onsite.errors import UsageError
from onsite.knowledge import RobotKnowledge
from onsite.scenario import Scenario


def own_knowledge(spec: str, sc: Scenario, robot: str, seed: int = 0) -> RobotKnowledge:
    """``robot``'s knowledge from ``spec`` (``learned[:N]``, ``paper_tables`` or a path)."""
    from onsite.knowledge_sets import _check_places, paper_tables

    name, _, arg = spec.partition(":")
    if name == "learned":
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
    _check_places(spec, knowledge[robot], sc)
    return knowledge[robot]


def learn_own(sc: Scenario, robot: str, seed: int = 0, visits: int | None = None) -> RobotKnowledge:
    """What ``robot`` learns from its own simulated visits (the same as in a whole-scenario run)."""
    from onsite.spatial_concepts import SpatialConceptConfig, generate_sessions
    from onsite.spatial_concepts.learn_knowledge import learn

    learned = learn(robot, generate_sessions(sc, robot, seed=seed, visits=visits),
                    place_words=sc.zone_of(robot).rooms, config=SpatialConceptConfig(),
                    seed=seed).knowledge
    order = [o for o in sc.objects if o in learned.objects]
    return learned.model_copy(update={"objects": {o: learned.objects[o] for o in order}})
