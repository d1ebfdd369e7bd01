"""Named knowledge sets: ``learned`` (spatial concepts), ``learned:N``, ``paper_tables``, or a path.

The names are registered (``KNOWLEDGE_SETS``) with lazy targets, so listing them imports neither
the learner nor a scenario.
"""

from __future__ import annotations

import json
import re
from collections.abc import Callable
from importlib import resources
from pathlib import Path
from typing import TYPE_CHECKING

from onsite.errors import UsageError
from onsite.registry import Registry

if TYPE_CHECKING:
    from onsite.knowledge import KnowledgeSet, RobotKnowledge
    from onsite.scenario import Scenario

DEFAULT_KNOWLEDGE = "learned"
KnowledgeMaker = Callable[[str, "Scenario", int], "KnowledgeSet"]
"""Makes a set from what follows ``NAME:`` in the spec, the scenario and the seed."""

KNOWLEDGE_SETS: Registry[KnowledgeMaker] = Registry("knowledge set")
KNOWLEDGE_SETS.register("learned", "onsite.knowledge_sets:learned_set",
                        "each robot learns its own from simulated visits (learned:N: N per room)")
KNOWLEDGE_SETS.register("paper_tables", "onsite.knowledge_sets:paper_tables_set",
                        "the paper's two probability tables (Robot1 on 1F, Robot2 on 2F)")
_FORMS = {"learned": ("learned", "learned:VISITS"), "paper_tables": ("paper_tables",)}


def knowledge_set_names() -> list[str]:
    """The registered set names (``learned``, ``paper_tables``); nothing is imported."""
    return KNOWLEDGE_SETS.names()


def knowledge_set_forms() -> list[str]:
    """Every form a set is written in (``learned``, ``learned:VISITS``, ``paper_tables``)."""
    return [form for name in KNOWLEDGE_SETS.names() for form in _FORMS.get(name, (name,))]


def paper_tables() -> KnowledgeSet:
    """The paper's two probability tables (Robot1 on 1F, Robot2 on 2F)."""
    from onsite.knowledge import RobotKnowledge

    text = (resources.files("onsite") / "scenarios" / "paper_tables.json").read_text()
    return {k: RobotKnowledge.model_validate(v) for k, v in json.loads(text).items()}


def paper_tables_set(arg: str, scenario: Scenario, seed: int) -> KnowledgeSet:
    """``paper_tables``: the same tables for any seed."""
    if arg:
        raise UsageError(f"paper_tables takes nothing after ':', not {arg!r}", param="knowledge")
    return paper_tables()


def learned_set(arg: str, scenario: Scenario, seed: int) -> KnowledgeSet:
    """``learned`` (the scenario's visits per room) or ``learned:N`` (N visits per room)."""
    from onsite.spatial_concepts import learned_knowledge

    if arg and not (re.fullmatch(r"[0-9]{1,9}", arg) and int(arg) > 0):
        raise UsageError(f"bad knowledge 'learned:{arg}': use learned:N with N visits per room,"
                         " N >= 1", param="knowledge")
    return learned_knowledge(scenario, seed=seed, visits=int(arg) if arg else None)


def resolve_knowledge(spec: str, scenario: Scenario, seed: int = 0) -> KnowledgeSet:
    """Knowledge for every robot of ``scenario`` from a set name or a file/folder path."""
    name, _, arg = spec.partition(":")
    if name in KNOWLEDGE_SETS:
        knowledge = KNOWLEDGE_SETS.load(name)(arg, scenario, seed)
    elif Path(spec).exists():
        from onsite.knowledge import load_knowledge_path

        knowledge = load_knowledge_path(Path(spec))
    else:
        raise UsageError(f"{KNOWLEDGE_SETS.unknown(spec)}; learned:VISITS sets the visits per room,"
                         " and a path reads a knowledge JSON file or folder", param="knowledge")
    missing = [r for r in scenario.robots if r not in knowledge]
    if missing:
        raise UsageError(
            f"knowledge {spec!r} has no entry for robot(s) {', '.join(missing)} of scenario "
            f"{scenario.name}; give knowledge for every robot", param="knowledge"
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
                f"of its zone {zone.id}; use one of {', '.join(zone.rooms)}", param="knowledge"
            )
