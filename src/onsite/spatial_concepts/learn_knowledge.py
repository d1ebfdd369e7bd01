"""Learning one robot's knowledge from its observations, and every robot of a scenario."""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Sequence
from typing import Any

import numpy as np
from pydantic import BaseModel

from onsite.core.documents import JsonObject
from onsite.errors import UsageError
from onsite.knowledge import RobotKnowledge
from onsite.scenario import Scenario
from onsite.spatial_concepts.config import SpatialConceptConfig
from onsite.spatial_concepts.informative import place_names
from onsite.spatial_concepts.naming import layout, region_places, to_knowledge
from onsite.spatial_concepts.observations import Observation, check_vocabularies, segmented
from onsite.spatial_concepts.particle_filter import SpatialConceptLearner
from onsite.spatial_concepts.priors import adapt, feature_base
from onsite.spatial_concepts.sessions import generate_sessions

log = logging.getLogger(__name__)

Progress = Callable[[int, int], None]


class SessionAssignment(BaseModel):
    """Which concept and region the learner put one session in, and the place of that region."""

    concept: int
    region: int
    place: str | None


class Learned(BaseModel):
    """A robot's learned knowledge and every session's assignment, in the log's order."""

    knowledge: RobotKnowledge
    sessions: list[SessionAssignment]

    def to_data(self) -> JsonObject:
        """The knowledge as JSON data with a ``sessions`` list (still loadable as knowledge)."""
        data = self.knowledge.model_dump(mode="json")
        data["sessions"] = [s.model_dump(mode="json") for s in self.sessions]
        return data


def learn_robot(robot: str, observations: Sequence[Observation], **options: Any) -> RobotKnowledge:
    """The robot's knowledge only (``learn`` without the sessions' assignments)."""
    return learn(robot, observations, **options).knowledge


def learn(
    robot: str,
    observations: Sequence[Observation],
    *,
    place_words: Sequence[str] | None = None,
    config: SpatialConceptConfig | None = None,
    seed: int = 0,
    progress: Progress | None = None,
    unit: float = 1.0,
) -> Learned:
    """Learn a robot's knowledge from its sessions, in order, with every session's assignment.

    Seeded and reproducible. ``place_words`` are the words that may name a place (default:
    the words taken as place names with ``word_weights="informative"``, recorded in the
    knowledge's ``source.place_names``; else every word heard); ``config`` defaults to
    ``SpatialConceptConfig.for_logs()``. With informative weights a place lists only place
    names among its words. ``unit``: the log's map units per metre (100: centimetres), so that
    the places' poses are in metres (their means stay in the log's units).
    """
    if not observations:
        raise UsageError(f"robot {robot}: no observations to learn from")
    if not (math.isfinite(unit) and unit > 0):
        raise UsageError(f"unit {unit}: give the log's map units per metre, a number > 0 "
                         "(1: metres, 100: centimetres)", param="unit")
    observations = segmented(observations)
    check_vocabularies(observations, f"robot {robot}")
    cfg = adapt(config or SpatialConceptConfig.for_logs(), observations)
    words = _first_seen([*(place_words or []), *(w for o in observations for w in o.words)])
    objects = _first_seen([obj for o in observations for obj in o.objects])
    origin = _origin(observations) if cfg.centre else (0.0, 0.0)
    features = len(observations[0].features or [])
    learner = SpatialConceptLearner(
        words, objects, config=cfg, features=features, origin=origin, seed=seed,
        feature_base=feature_base(observations),
    )
    learner.fit(observations, progress)
    learner.refine()
    source: JsonObject = {
        "kind": "learned", "config": cfg.record(), "seed": seed,
        "observations": len(observations), "origin": [round(v, 6) for v in origin],
        "unit": unit,
    }
    log.info("robot %s: learned from %d observations", robot, len(observations))
    names, listed = _place_names(learner, words, place_words, source)
    knowledge = to_knowledge(robot, learner.estimates(), words=words, objects=objects,
                             place_words=names, config=cfg, source=source, listed=listed,
                             unit=unit)
    sessions = _assignments(learner, words, names, cfg, listed)
    return Learned(knowledge=knowledge, sessions=sessions)


def _place_names(learner: SpatialConceptLearner, words: list[str],
                 place_words: Sequence[str] | None,
                 source: JsonObject) -> tuple[list[str], list[str] | None]:
    """The words that may name a place and those a place may list (None: every word).

    With informative weights, the words the learner took as place names (also recorded in
    ``source.place_names``, most informative first) unless ``place_words`` are given.
    """
    given = list(place_words or [])
    if learner.config.word_weights != "informative":
        return given or words, None
    informative = place_names(words, learner.word_weights, learner.local_words)
    source["place_names"] = informative
    names = given or list(informative) or words
    return names, list(informative) or names


def _assignments(learner: SpatialConceptLearner, words: Sequence[str],
                 place_words: Sequence[str], cfg: SpatialConceptConfig,
                 listed: Sequence[str] | None) -> list[SessionAssignment]:
    """Every session's concept, region and the place that region belongs to."""
    est = learner.estimates()
    keep, groups = layout(est, words=words, place_words=place_words, config=cfg, listed=listed)
    places = region_places(keep, groups, est.mean.shape[0])
    concepts, regions = learner.assignments()
    return [SessionAssignment(concept=int(c), region=int(k), place=places[int(k)])
            for c, k in zip(concepts, regions, strict=True)]


def learn_scenario(scenario: Scenario, **options: Any) -> dict[str, RobotKnowledge]:
    """Every robot's knowledge only (``learn_scenario_sessions`` without the assignments)."""
    return {r: x.knowledge for r, x in learn_scenario_sessions(scenario, **options).items()}


def learn_scenario_sessions(
    scenario: Scenario,
    *,
    seed: int = 0,
    visits: int | None = None,
    config: SpatialConceptConfig | None = None,
    progress: Progress | None = None,
) -> dict[str, Learned]:
    """Generate every robot's sessions and learn them (no cache), with the paper's defaults."""
    sessions = {
        r: generate_sessions(scenario, r, seed=seed, visits=visits) for r in scenario.robots
    }
    total, done = sum(len(s) for s in sessions.values()), 0
    out: dict[str, Learned] = {}
    for robot, obs in sessions.items():

        def tick(n: int, _: int, base: int = done) -> None:
            if progress is not None:
                progress(base + n, total)

        x = learn(robot, obs, place_words=scenario.zone_of(robot).rooms,
                  config=config or SpatialConceptConfig(), seed=seed, progress=tick)
        k = x.knowledge
        order = [o for o in scenario.objects if o in k.objects]
        ordered = k.model_copy(update={"objects": {o: k.objects[o] for o in order}})
        out[robot] = x.model_copy(update={"knowledge": ordered})
        done += len(obs)
    return out


def _first_seen(items: Sequence[str]) -> list[str]:
    """Unique items in order of first appearance."""
    return list(dict.fromkeys(items))


def _origin(observations: Sequence[Observation]) -> tuple[float, float]:
    """The centre of the positions' bounding box (the learner's coordinate origin)."""
    xy = np.array([(o.x, o.y) for o in observations])
    mid = (xy.min(axis=0) + xy.max(axis=0)) / 2.0
    return float(mid[0]), float(mid[1])
