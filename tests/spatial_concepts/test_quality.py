"""The issue's quality targets on the paper's house, over several seeds."""

from __future__ import annotations

import pytest

from onsite.knowledge import RobotKnowledge
from onsite.scenario import Scenario
from onsite.spatial_concepts import (
    SpatialConceptConfig,
    generate_sessions,
    learn_robot,
    learn_scenario,
)

Learned = dict[int, dict[str, RobotKnowledge]]


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_one_place_per_room_named_by_its_word(
    house: Scenario, learned_by_seed: Learned, seed: int
) -> None:
    for robot, k in learned_by_seed[seed].items():
        rooms = house.zone_of(robot).rooms
        assert k.place_names() == rooms


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_objects_are_placed_in_their_true_room(
    house: Scenario, learned_by_seed: Learned, seed: int
) -> None:
    for robot, k in learned_by_seed[seed].items():
        zone_objects = [o for o in house.objects.values() if o.room in house.zone_of(robot).rooms]
        assert set(k.objects) == {o.id for o in zone_objects}
        right = sum(k.ranked_places(o.id)[0][0] == o.room for o in zone_objects)
        assert right >= 0.9 * len(zone_objects)


def test_places_carry_words_and_gaussians(house: Scenario, learned_by_seed: Learned) -> None:
    for robot, k in learned_by_seed[0].items():
        for place in k.places:
            assert place.name in place.words and len(place.words) == 5
            assert place.mean is not None and house.rooms[place.name].contains(*place.mean)
            assert place.covariance is not None
        assert k.source["kind"] == "learned" and k.source["observations"] == 150
        assert k.source["config"]["alpha"] == 2.0 and k.source["seed"] == 0
        assert all(0 < p.marginal < 1 for p in k.objects.values()), robot


def test_seeded_learning_is_identical(house: Scenario, learned_by_seed: Learned) -> None:
    assert learn_scenario(house, seed=1) == learned_by_seed[1]


def test_unmerged_duplicates_are_disambiguated(house: Scenario) -> None:
    cfg = SpatialConceptConfig(merge_duplicate_names=False, min_region_mass=0.0)
    k = learn_scenario(house, seed=3, visits=10, config=cfg)["robot2"]
    names = k.place_names()
    assert len(set(names)) == len(names)
    assert {n.rsplit("_", 1)[0] if n[-1].isdigit() else n for n in names} <= set(
        house.zone_of("robot2").rooms
    )


def test_a_map_far_from_the_origin_learns_the_same_places(house: Scenario) -> None:
    """kappa0 = 1 and m0 = 0 would pull regions toward (0, 0): positions are centred first."""
    obs = generate_sessions(house, "robot1", seed=4, visits=15)
    far = [o.model_copy(update={"x": o.x + 250.0, "y": o.y - 400.0}) for o in obs]
    rooms = house.zone_of("robot1").rooms
    near_k = learn_robot("robot1", obs, place_words=rooms, seed=4)
    far_k = learn_robot("robot1", far, place_words=rooms, seed=4)
    assert far_k.place_names() == near_k.place_names() == rooms
    for a, b in zip(near_k.places, far_k.places, strict=True):
        assert a.mean is not None and b.mean is not None
        assert abs(b.mean[0] - 250.0 - a.mean[0]) < 0.3 and abs(b.mean[1] + 400.0 - a.mean[1]) < 0.3
