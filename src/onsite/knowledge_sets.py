"""Named knowledge sets: ``learned`` (spatial concepts), ``paper_tables``, or a path."""

from __future__ import annotations

import json
import re
from importlib import resources
from pathlib import Path

from onsite.errors import UsageError
from onsite.knowledge import KnowledgeSet, RobotKnowledge, load_knowledge_path
from onsite.scenario import Scenario

DEFAULT_KNOWLEDGE = "learned"


def paper_tables() -> KnowledgeSet:
    """The paper's two probability tables (Robot1 on 1F, Robot2 on 2F)."""
    text = (resources.files("onsite") / "scenarios" / "paper_tables.json").read_text()
    return {k: RobotKnowledge.model_validate(v) for k, v in json.loads(text).items()}


def _learned(spec: str, scenario: Scenario, seed: int) -> KnowledgeSet:
    """``learned`` (the scenario's visits per room) or ``learned:N`` (N visits per room)."""
    from onsite.spatial_concepts import learned_knowledge

    visits = spec.partition(":")[2]
    if visits and not (re.fullmatch(r"[0-9]{1,9}", visits) and int(visits) > 0):
        raise UsageError(f"bad knowledge {spec!r}: use learned:N with N visits per room, N >= 1")
    return learned_knowledge(scenario, seed=seed, visits=int(visits) if visits else None)


def resolve_knowledge(spec: str, scenario: Scenario, seed: int = 0) -> KnowledgeSet:
    """Knowledge for every robot of ``scenario`` from a set name or a file/folder path."""
    if spec == "paper_tables":
        knowledge = paper_tables()
    elif spec == "learned" or spec.startswith("learned:"):
        knowledge = _learned(spec, scenario, seed)
    elif Path(spec).exists():
        knowledge = load_knowledge_path(Path(spec))
    else:
        raise UsageError(
            f"unknown knowledge {spec!r}: use learned, learned:VISITS, paper_tables, or a JSON "
            "file/folder"
        )
    missing = [r for r in scenario.robots if r not in knowledge]
    if missing:
        raise UsageError(
            f"knowledge {spec!r} has no entry for robot(s) {', '.join(missing)} of scenario "
            f"{scenario.name}; give knowledge for every robot"
        )
    for robot in scenario.robots:
        _check_places(spec, knowledge[robot], scenario)
    return {r: knowledge[r] for r in scenario.robots}


def _check_places(spec: str, k: RobotKnowledge, scenario: Scenario) -> None:
    """Every place of a robot's knowledge must be a room of its zone (else it navigates nowhere)."""
    zone = scenario.zone_of(k.robot)
    for n, name in enumerate(k.place_names()):
        if name not in zone.rooms:
            raise UsageError(
                f"knowledge {spec!r}: robot {k.robot}: places.{n}.name {name!r} is not a room "
                f"of its zone {zone.id}; use one of {', '.join(zone.rooms)}"
            )
