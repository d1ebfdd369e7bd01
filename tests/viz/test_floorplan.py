"""The floor plan: floors side by side, doors on shared walls, place names to rooms."""

from __future__ import annotations

import math
from itertools import combinations
from pathlib import Path

import pytest

from helpers import knowledge_for, tiny_scenario_dict, write_scenario
from onsite.scenario import Scenario, load_scenario
from onsite.viz import floor_plan
from onsite.viz.floorplan import ROBOT_SPREAD, SPOT_MARGIN, floors, spot_offsets
from onsite.viz.replay import place_rooms


def _overlap(a: list[tuple[float, float]], b: list[tuple[float, float]]) -> bool:
    ax, ay = [p[0] for p in a], [p[1] for p in a]
    bx, by = [p[0] for p in b], [p[1] for p in b]
    return min(ax) < max(bx) and min(bx) < max(ax) and min(ay) < max(by) and min(by) < max(ay)


def test_floors_that_overlap_in_the_file_are_drawn_side_by_side(house: Scenario) -> None:
    plan = floor_plan(house.site)
    assert floors(house.site) == [["1F"], ["2F"]]
    for a, b in combinations(plan.rooms.values(), 2):
        assert not _overlap(a.outline, b.outline), (a.id, b.id)
    shifts = {house.site.zone_of(r).id: {plan.rooms[x.id].shift for x in house.site.rooms_of(r)}
              for r in house.site.robots}
    assert all(len(s) == 1 for s in shifts.values())  # a floor moves as one piece
    assert shifts["1F"] != shifts["2F"]


def test_zones_sharing_a_room_stay_where_the_file_puts_them() -> None:
    arena = load_scenario("robocup_arena")
    plan = floor_plan(arena.site)
    assert floors(arena.site) == [["A", "B"]]
    for rid, room in arena.site.rooms.items():
        assert plan.rooms[rid].outline == room.vertices
    assert plan.rooms["gather"].gather and plan.rooms["gather"].zones == ["A", "B"]


def test_every_door_is_on_the_wall_both_rooms_share(house: Scenario) -> None:
    plan = floor_plan(house.site)
    assert len(plan.doors) == sum(len(z.doors) for z in house.site.zones.values())
    for d in plan.doors:
        for rid in (d.a, d.b):
            xs = [p[0] for p in plan.rooms[rid].outline]
            ys = [p[1] for p in plan.rooms[rid].outline]
            on_edge = d.at[0] in (min(xs), max(xs)) or d.at[1] in (min(ys), max(ys))
            inside = min(xs) <= d.at[0] <= max(xs) and min(ys) <= d.at[1] <= max(ys)
            assert on_edge and inside, (d, rid)


def test_place_names_resolve_like_the_robots_do(house: Scenario) -> None:
    plan = floor_plan(house.site)
    assert plan.resolve("robot1", "kitchen") == "kitchen"
    assert plan.resolve("robot1", "refrigerator") == "kitchen"  # a word heard only in the kitchen
    assert plan.resolve("robot2", "refrigerator") is None  # not a word of robot2's zone
    assert plan.resolve("robot1", "nowhere") is None


@pytest.mark.parametrize("name", ["robocup_arena", "shared_floor_home", "paper_house"])
def test_robots_that_may_share_a_room_have_their_own_spots_inside_it(name: str) -> None:
    """In every room a robot can enter, its spot is inside the walls (with a margin) and apart
    from the spot of every other robot that can enter the room."""
    plan = floor_plan(load_scenario(name).site)
    for rid, room in plan.rooms.items():
        x0, y0, x1, y1 = (min(p[0] for p in room.outline), min(p[1] for p in room.outline),
                          max(p[0] for p in room.outline), max(p[1] for p in room.outline))
        here = [r for r, spec in plan.robots.items() if rid in plan.zones[spec.zone]]
        spots = {r: plan.spot(r, rid) for r in here}
        for r, (x, y) in spots.items():
            assert x0 + SPOT_MARGIN - 1e-9 <= x <= x1 - SPOT_MARGIN + 1e-9, (r, rid, x)
            assert y0 + SPOT_MARGIN - 1e-9 <= y <= y1 - SPOT_MARGIN + 1e-9, (r, rid, y)
        for a, b in combinations(here, 2):
            assert math.dist(spots[a], spots[b]) >= 0.6, (rid, a, b, spots)


def test_a_robot_alone_on_its_floor_stands_in_the_middle(house: Scenario) -> None:
    plan = floor_plan(house.site)
    for robot, spec in plan.robots.items():
        assert plan.spot(robot, spec.start) == plan.rooms[spec.start].centre


def test_many_robots_in_a_small_room_stay_inside_and_apart(tmp_path: Path) -> None:
    offsets = spot_offsets(9)
    assert len(set(offsets)) == 9 and max(abs(x) for x, _ in offsets) == ROBOT_SPREAD
    data = tiny_scenario_dict()
    data["robots"] = [{"id": f"r{i}", "zone": "A", "start": "a_hall"} for i in range(9)]
    plan = floor_plan(load_scenario(write_scenario(tmp_path, data)).site)
    spots = [plan.spot(f"r{i}", "a_hall") for i in range(9)]  # a_hall is 2 m x 2 m
    assert all(SPOT_MARGIN <= x <= 2 - SPOT_MARGIN and SPOT_MARGIN <= y <= 2 - SPOT_MARGIN
               for x, y in spots)
    assert min(math.dist(a, b) for a, b in combinations(spots, 2)) >= 0.45


def test_polygon_rooms_and_places_known_only_by_their_mean(tmp_path: Path) -> None:
    data = tiny_scenario_dict()
    pentagon = [[4, 0], [6, 0], [6.5, 1], [6, 2], [4, 2]]
    data["zones"][1]["rooms"][2] = {"id": "b_bed", "polygon": pentagon, "words": ["b_bed", "bed"]}
    site = load_scenario(write_scenario(tmp_path, data)).site
    plan = floor_plan(site)
    bed = plan.rooms["b_bed"]
    assert len(bed.outline) == 5 and bed.shift != (0.0, 0.0)  # zone B is drawn beside zone A
    k = knowledge_for("r2", ["b_hall", "a sleepy spot"],
                      {"cup": (0.1, {"b_hall": 0.2, "a sleepy spot": 0.8})})
    k.places[1].mean = [6.2, 1.0]  # in the scenario's own frame: inside b_bed's pointed end
    assert place_rooms(plan, "r2", k) == {"b_hall": "b_hall", "a sleepy spot": "b_bed"}
    k.places[1].mean = [20.0, 20.0]
    assert place_rooms(plan, "r2", k)["a sleepy spot"] is None
