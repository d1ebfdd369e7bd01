"""Learning sessions generated from a scenario, following the paper's Preprocessing section.

Each robot visits the rooms of its zone in the zone's order (the paper's learning order),
``visits`` sessions per room. A session holds a position inside the room, one to three
words drawn from the room's place words (each replaced by a noise word at the scenario's
rate), and detector output: every object of the room is reported unless missed, and every
other object of the zone is reported at the false-positive rate.
"""

from __future__ import annotations

import zlib

import numpy as np
from pydantic import ValidationError

from onsite import limits
from onsite.errors import UsageError
from onsite.scenario import Room, Scenario
from onsite.spatial_concepts.observations import Observation, explain_problem

MAX_VISITS = limits.MAX_VISITS_PER_ROOM


def generate_sessions(
    scenario: Scenario, robot: str, *, seed: int = 0, visits: int | None = None
) -> list[Observation]:
    """The robot's sessions in the paper's order; the same (scenario, robot, seed) => same list."""
    if robot not in scenario.robots:
        known = ", ".join(scenario.robots)
        raise UsageError(f"unknown robot {robot!r} in scenario {scenario.name}; use one of {known}")
    count = scenario.learning.visits_per_room if visits is None else visits
    if not 1 <= count <= MAX_VISITS:
        raise UsageError(f"visits must be between 1 and {MAX_VISITS:,} per room (got {count})")
    rooms = len(scenario.zone_of(robot).rooms)
    if count * rooms > limits.MAX_LEARNED_SESSIONS:
        raise UsageError(f"{count:,} visits to each of {robot}'s {rooms} rooms make "
                         f"{count * rooms:,} sessions; a robot learns from at most "
                         f"{limits.MAX_LEARNED_SESSIONS:,}: use at most "
                         f"{limits.MAX_LEARNED_SESSIONS // rooms:,} "
                         "visits")
    rng = np.random.default_rng([seed, zlib.crc32(robot.encode())])
    zone_objects = [o for o in scenario.objects.values() if o.room in scenario.zone_of(robot).rooms]
    out = []
    for room in scenario.rooms_of(robot):
        here = {o.id for o in zone_objects if o.room == room.id}
        for _ in range(count):
            x, y = _position(room, rng)
            words = _words(scenario, room, rng)
            objects = [o.id for o in zone_objects if _detected(o.id in here, scenario, rng)]
            out.append(_session(scenario, room, x, y, words, objects))
    return out


def _session(scenario: Scenario, room: Room, x: float, y: float, words: list[str],
             objects: list[str]) -> Observation:
    """One session; a word or object id a session cannot hold (a control character) is a
    UsageError naming the scenario and the room."""
    try:
        return Observation(x=x, y=y, words=words, objects=objects)
    except ValidationError as err:
        raise UsageError(f"scenario {scenario.name}, room {room.id}: "
                         f"{explain_problem(err)}") from None


def _position(room: Room, rng: np.random.Generator) -> tuple[float, float]:
    """A uniform point inside the room's outline (rejection sampling in its bounding box)."""
    v = np.asarray(room.vertices, dtype=float)
    lo, hi = v.min(axis=0), v.max(axis=0)
    for _ in range(1000):
        x, y = rng.uniform(lo, hi)
        if room.contains(float(x), float(y)):
            return round(float(x), 3), round(float(y), 3)
    cx, cy = room.centre
    return round(cx, 3), round(cy, 3)


def _words(scenario: Scenario, room: Room, rng: np.random.Generator) -> list[str]:
    """One to three place words of the room; each becomes a noise word at the noise rate."""
    settings = scenario.learning
    lo, hi = settings.words_per_session
    vocabulary = room.words or [room.name_word]
    n = int(rng.integers(lo, hi + 1))
    picks = rng.choice(len(vocabulary), size=min(n, len(vocabulary)), replace=False)
    out = []
    for i in picks:
        noisy = settings.noise_words and rng.random() < settings.noise_word_rate
        out.append(str(rng.choice(settings.noise_words)) if noisy else vocabulary[int(i)])
    return out


def _detected(present: bool, scenario: Scenario, rng: np.random.Generator) -> bool:
    """Detector output for one object: a hit unless missed, or a false positive."""
    rate = 1.0 - scenario.learning.miss_rate if present else scenario.learning.false_positive_rate
    return bool(rng.random() < rate)
