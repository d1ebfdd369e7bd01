"""Learning one robot's knowledge from its observations, and every robot of a scenario."""

from __future__ import annotations

import logging
from collections.abc import Callable, Sequence

import numpy as np

from onsite.errors import UsageError
from onsite.knowledge import RobotKnowledge
from onsite.scenario import Scenario
from onsite.spatial_concepts.config import SpatialConceptConfig
from onsite.spatial_concepts.learner import SpatialConceptLearner
from onsite.spatial_concepts.naming import to_knowledge
from onsite.spatial_concepts.observations import Observation
from onsite.spatial_concepts.sessions import generate_sessions

log = logging.getLogger(__name__)

Progress = Callable[[int, int], None]


def learn_robot(
    robot: str,
    observations: Sequence[Observation],
    *,
    place_words: Sequence[str] | None = None,
    config: SpatialConceptConfig | None = None,
    seed: int = 0,
    progress: Progress | None = None,
) -> RobotKnowledge:
    """Learn a robot's on-site knowledge from its sessions, in order; seeded and reproducible.

    ``place_words`` are the words that may name a place (default: every word heard).
    """
    if not observations:
        raise UsageError(f"robot {robot}: no observations to learn from")
    cfg = config or SpatialConceptConfig()
    words = _first_seen([*(place_words or []), *(w for o in observations for w in o.words)])
    objects = _first_seen([obj for o in observations for obj in o.objects])
    origin = _origin(observations) if cfg.centre else (0.0, 0.0)
    features = len(observations[0].features or [])
    learner = SpatialConceptLearner(
        words, objects, config=cfg, features=features, origin=origin, seed=seed
    )
    learner.fit(observations, progress)
    source = {
        "kind": "learned", "config": cfg.record(), "seed": seed,
        "observations": len(observations), "origin": [round(v, 6) for v in origin],
    }
    log.info("robot %s: learned from %d observations", robot, len(observations))
    return to_knowledge(
        robot, learner.estimates(), words=words, objects=objects,
        place_words=list(place_words) if place_words else words, config=cfg, source=source,
    )


def learn_scenario(
    scenario: Scenario,
    *,
    seed: int = 0,
    visits: int | None = None,
    config: SpatialConceptConfig | None = None,
    progress: Progress | None = None,
) -> dict[str, RobotKnowledge]:
    """Generate every robot's sessions and learn its knowledge (no cache)."""
    sessions = {
        r: generate_sessions(scenario, r, seed=seed, visits=visits) for r in scenario.robots
    }
    total, done = sum(len(s) for s in sessions.values()), 0
    out: dict[str, RobotKnowledge] = {}
    for robot, obs in sessions.items():

        def tick(n: int, _: int, base: int = done) -> None:
            if progress is not None:
                progress(base + n, total)

        k = learn_robot(robot, obs, place_words=scenario.zone_of(robot).rooms,
                        config=config, seed=seed, progress=tick)
        order = [o for o in scenario.objects if o in k.objects]
        out[robot] = k.model_copy(update={"objects": {o: k.objects[o] for o in order}})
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
