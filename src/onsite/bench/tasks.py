"""Experiment 1 task sets: the paper's four instruction types, generated per its protocol.

A task set read from a file may use type labels of its own; the paper's four come first in
every table, in the paper's order, and other labels after them (``type_order``).

Random: single-object instructions, ``per_zone`` objects from each zone (floor), placement
ignored. Hard-to-Predict / Common-Sense: one hard / one commonsense object from each zone.
Mixed: one hard and one commonsense object, one from each zone. Seeded: the same seed gives
the same tasks, wording included. This module reads the scenario's ground truth (true rooms,
placement classes): only the benchmark may.
"""

from __future__ import annotations

import itertools
from collections.abc import Callable, Iterable
from typing import Annotated, Literal, TypeVar, get_args

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, field_validator

from onsite.bench.wording import object_name, sentence
from onsite.errors import UsageError
from onsite.limits import MAX_ID_CHARS, MAX_INSTRUCTION_CHARS, MAX_TASK_OBJECTS
from onsite.planning.decompose.lexicon import Lexicon
from onsite.scenario import Scenario

TYPE_TITLES = {"random": "Random", "hard": "Hard-to-Predict", "commonsense": "Common-Sense",
               "mixed": "Mixed"}
PAPER_COUNTS = {"random": 20, "hard": 10, "commonsense": 10, "mixed": 10}


TaskType = Literal["random", "hard", "commonsense", "mixed"]


class Task(BaseModel):
    """One benchmark instruction and the objects it asks for (one JSONL line); its type is one
    of the paper's four or any label of the task set's own."""

    model_config = ConfigDict(extra="forbid")

    id: str = Field(min_length=1, max_length=MAX_ID_CHARS)
    type: str = Field(min_length=1, max_length=MAX_ID_CHARS)
    instruction: str = Field(min_length=1, max_length=MAX_INSTRUCTION_CHARS)
    objects: list[Annotated[str, Field(min_length=1, max_length=MAX_ID_CHARS)]] = Field(
        min_length=1, max_length=MAX_TASK_OBJECTS)

    @field_validator("type")
    @classmethod
    def _printable(cls, label: str) -> str:
        """A type label heads a table column: printable text, not blank."""
        if not label.strip() or not label.isprintable():
            raise ValueError("a type label is printable text on one line, not blank")
        return label


TASK_TYPES: tuple[str, ...] = get_args(TaskType)


def type_order(found: Iterable[str]) -> list[str]:
    """The type labels found, the paper's four first (in the paper's order), then the others
    in the order they first appear."""
    seen = list(dict.fromkeys(found))
    return [t for t in TASK_TYPES if t in seen] + [t for t in seen if t not in TASK_TYPES]


def zone_objects(scenario: Scenario, placement: str | None = None) -> dict[str, list[str]]:
    """Objects by the one zone that holds their room (objects in shared rooms are left out)."""
    out: dict[str, list[str]] = {z: [] for z in scenario.zones}
    for o in scenario.objects.values():
        zones = scenario.zones_holding(o.room)
        if len(zones) == 1 and (placement is None or o.placement == placement):
            out[zones[0]].append(o.id)
    return out


def generate_tasks(scenario: Scenario, seed: int = 0, per_zone: int = 10,
                   combined: int = 10) -> list[Task]:
    """The paper's task set for ``scenario``: Random, Hard-to-Predict, Common-Sense, Mixed."""
    if len(scenario.zones) < 2:
        raise UsageError(f"scenario {scenario.name} has one zone; Experiment 1 needs two or more")
    rng = np.random.default_rng(seed)
    combos = {
        "random": _random_singles(scenario, rng, per_zone),
        "hard": _one_per_zone(rng, [_pool(scenario, "hard")], combined),
        "commonsense": _one_per_zone(rng, [_pool(scenario, "commonsense")], combined),
        "mixed": _mixed(scenario, rng, combined),
    }
    lexicon = Lexicon({o.id: list(o.aliases) for o in scenario.objects.values()})
    tasks = []
    for kind in TASK_TYPES:
        for i, objects in enumerate(combos[kind], start=1):
            text = _instruction(scenario, objects, lexicon, rng)
            tasks.append(Task(id=f"{kind}-{i:02d}", type=kind, instruction=text, objects=objects))
    return tasks


def _pool(scenario: Scenario, placement: str) -> list[list[str]]:
    """One object list per zone, of one placement class; an empty one is a usage error."""
    pools = list(zone_objects(scenario, placement).values())
    if not all(pools):
        raise UsageError(f"scenario {scenario.name}: some zone has no {placement!r} objects; "
                         f"mark objects with placement: {placement}")
    return pools


def _random_singles(scenario: Scenario, rng: np.random.Generator, per_zone: int) -> list[list[str]]:
    """``per_zone`` distinct objects from each zone, one per instruction, in shuffled order."""
    chosen: list[list[str]] = []
    for objects in zone_objects(scenario).values():
        if not objects:
            continue
        picks = rng.choice(len(objects), size=per_zone, replace=per_zone > len(objects))
        chosen += [[objects[int(i)]] for i in picks]
    order = rng.permutation(len(chosen))
    return [chosen[int(i)] for i in order]


def _one_per_zone(rng: np.random.Generator, layouts: list[list[list[str]]],
                  n: int) -> list[list[str]]:
    """``n`` combinations taking one object from each zone's pool; distinct while they last."""
    every = [list(c) for pools in layouts for c in itertools.product(*pools)]
    picks = rng.choice(len(every), size=n, replace=n > len(every))
    return [every[int(i)] for i in picks]


def _mixed(scenario: Scenario, rng: np.random.Generator, n: int) -> list[list[str]]:
    """One hard and the rest commonsense, one per zone; which zone gives the hard one alternates."""
    hard, common = _pool(scenario, "hard"), _pool(scenario, "commonsense")
    layouts = [[hard[z] if z == k else common[z] for z in range(len(hard))] for k in range(len(hard))]
    out: list[list[str]] = []
    for k, layout in enumerate(layouts):
        share = n // len(layouts) + (1 if k < n % len(layouts) else 0)
        out += _one_per_zone(rng, [layout], share)
    order = rng.permutation(len(out))
    return [out[int(i)] for i in order]


def _instruction(scenario: Scenario, objects: list[str], lexicon: Lexicon,
                 rng: np.random.Generator) -> str:
    """A varied sentence naming exactly ``objects`` (re-drawn if a name would be read otherwise)."""
    text = ""
    for _ in range(20):
        names = [object_name(o, list(scenario.objects[o].aliases), rng) for o in objects]
        text = sentence(names, rng)
        if lexicon.find(text) == objects:
            return text
    return text


T = TypeVar("T")


def run_grid(task_sets: dict[int, list[Task]], names: list[str],
             run: Callable[[Task, int, str, int], T],
             progress: Callable[[int, int], None] | None = None) -> list[T]:
    """``run(task, index, name, seed)`` for every seed's task set and every name, in order;
    ``progress(done, total)`` after each."""
    total = sum(len(t) for t in task_sets.values()) * len(names)
    out: list[T] = []
    for seed, tasks in task_sets.items():
        for index, task in enumerate(tasks):
            for name in names:
                out.append(run(task, index, name, seed))
                if progress is not None:
                    progress(len(out), total)
    return out
