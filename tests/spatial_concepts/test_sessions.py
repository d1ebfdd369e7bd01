from __future__ import annotations

import pytest

from onsite.errors import UsageError
from onsite.scenario import Scenario
from onsite.spatial_concepts import Observation, generate_sessions


def test_paper_order_and_counts(house: Scenario, robot1_sessions: list[Observation]) -> None:
    rooms = house.rooms_of("robot1")
    assert len(robot1_sessions) == 30 * len(rooms) == 150
    for n, obs in enumerate(robot1_sessions):
        assert rooms[n // 30].contains(obs.x, obs.y)


def test_words_and_objects_follow_the_scenario(
    house: Scenario, robot1_sessions: list[Observation]
) -> None:
    rooms = house.rooms_of("robot1")
    noise = set(house.learning.noise_words)
    zone_objects = {o.id for o in house.objects.values() if o.room in house.zone_of("robot1").rooms}
    false_positives = 0
    for n, obs in enumerate(robot1_sessions):
        room = rooms[n // 30]
        assert 1 <= len(obs.words) <= 3
        assert set(obs.words) <= set(room.words) | noise
        assert set(obs.objects) <= zone_objects
        false_positives += sum(house.objects[o].room != room.id for o in obs.objects)
    assert false_positives < 0.1 * sum(len(o.objects) for o in robot1_sessions)


def test_seeded(house: Scenario, robot1_sessions: list[Observation]) -> None:
    assert generate_sessions(house, "robot1", seed=0) == robot1_sessions
    assert generate_sessions(house, "robot1", seed=1) != robot1_sessions
    assert len(generate_sessions(house, "robot2", visits=3)) == 15


def test_unknown_robot(house: Scenario) -> None:
    with pytest.raises(UsageError, match=r"unknown robot 'robot9'.*robot1"):
        generate_sessions(house, "robot9")
