"""Large generated sites for scale tests: a scenario file users can read and edit.

Rooms are 4 m squares on a grid, split into zones (about one zone per two robots, so robots
share zones); doors join grid neighbours of a zone. Robots differ: speeds, capacities 1-2, and
every fourth robot is a scout (no ``pick``) once each zone has a robot able to retrieve.
Objects get random rooms and generic labels.
"""

from __future__ import annotations

import math
import tempfile
from pathlib import Path

import numpy as np
import yaml

from onsite import files
from onsite.core.documents import JsonObject
from onsite.core.skills import Skill
from onsite.errors import UsageError
from onsite.scenario import Scenario

ROOM_SIZE = 4.0
MAX_GENERATED = {"rooms": 2_000, "robots": 100, "objects": 5_000}


def check_counts(rooms: int, robots: int, objects: int) -> None:
    """Usage errors for counts the generator cannot honour."""
    for what, n in (("rooms", rooms), ("robots", robots), ("objects", objects)):
        if not 1 <= n <= MAX_GENERATED[what]:
            raise UsageError(f"{n} {what}: give 1 to {MAX_GENERATED[what]:,}", param=what)
    if robots > 1 and rooms < 2 * _zone_count(robots):
        raise UsageError(f"{rooms} rooms: {robots} robots need at least "
                         f"{2 * _zone_count(robots)} rooms (two per zone)", param="rooms")


def _zone_count(robots: int) -> int:
    return max(1, math.ceil(robots / 2))


def generate_site(rooms: int, robots: int, objects: int, seed: int = 0) -> JsonObject:
    """The scenario file's data (see docs/scenario-format.md and docs/fleets-of-many.md)."""
    check_counts(rooms, robots, objects)
    rng = np.random.default_rng(seed)
    n_zones = min(_zone_count(robots), rooms)
    ids = [f"room{i:03d}" for i in range(rooms)]
    split = np.array_split(np.arange(rooms), n_zones)
    zones = [_zone(f"zone{z}", [ids[i] for i in part]) for z, part in enumerate(split)]
    bots = [_robot(i, zones[i % n_zones], rng, scout=i >= n_zones and i % 4 == 3)
            for i in range(robots)]
    objs = [{"id": f"item{j:04d}", "room": ids[int(rng.integers(rooms))],
             "aliases": [f"item {j}"]} for j in range(objects)]
    return {"name": f"generated_{rooms}r_{robots}b_{objects}o_s{seed}",
            "description": f"Generated site: {rooms} rooms, {robots} robots, {objects} objects "
                           f"(seed {seed}).",
            "zones": zones, "robots": bots, "objects": objs}


def _zone(zid: str, rooms: list[str]) -> JsonObject:
    width = max(1, math.ceil(math.sqrt(len(rooms))))
    cells = {r: divmod(i, width) for i, r in enumerate(rooms)}
    defs = [{"id": r, "rect": [c * ROOM_SIZE, row * ROOM_SIZE, (c + 1) * ROOM_SIZE,
                               (row + 1) * ROOM_SIZE], "words": [r]}
            for r, (row, c) in cells.items()]
    doors = [[a, b] for a in rooms for b in rooms if a < b and
             abs(cells[a][0] - cells[b][0]) + abs(cells[a][1] - cells[b][1]) == 1]
    return {"id": zid, "gather": rooms[0], "rooms": defs, "doors": doors}


def _robot(i: int, zone: JsonObject, rng: np.random.Generator, scout: bool) -> JsonObject:
    out: JsonObject = {"id": f"robot{i + 1}", "zone": zone["id"], "start": zone["gather"],
                           "speed": round(float(rng.uniform(0.3, 0.8)), 2),
                           "capacity": int(rng.integers(1, 3))}
    if scout:
        out["skills"], out["capacity"] = ["navigation", "object_detection"], 1
    return out


def fleet_scenario(spec: str, seed: int = 0) -> Scenario:
    """A built-in scenario or file, or ``generated:N`` (N robots, 4N rooms, 10N objects)."""
    from onsite.scenario import load_scenario

    if not spec.startswith("generated:"):
        return load_scenario(spec)
    count = spec.partition(":")[2]
    if not count.isdigit():
        raise UsageError(f"scenario {spec!r}: write generated:N with N robots, like generated:8")
    n = int(count)
    data = generate_site(rooms=4 * n, robots=n, objects=10 * n, seed=seed)
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / f"{data['name']}.yaml"
        files.write_atomic(path, yaml.safe_dump(data, sort_keys=False), "generated scenario")
        sc = load_scenario(path)
    return sc.model_copy(update={"source": spec})


def with_failure_rate(scenario: Scenario, rate: float) -> Scenario:
    """The scenario with every skill failing with probability ``rate`` in the simulator."""
    if not 0.0 <= rate <= 1.0:
        raise UsageError(f"failure rate {rate}: give a probability from 0 to 1", param="failure_rate")
    failure = dict.fromkeys(Skill, rate)
    sim = scenario.simulator.model_copy(update={"failure": failure})
    return scenario.model_copy(update={"simulator": sim})
