"""The floor plan: floors side by side, doors on shared walls, place names to rooms."""

from __future__ import annotations

from itertools import combinations
from pathlib import Path

from helpers import knowledge_for, tiny_scenario_dict, write_scenario
from onsite.scenario import Scenario, load_scenario
from onsite.site import Room
from onsite.viz import floor_plan
from onsite.viz.floorplan import floors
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


def test_robots_sharing_a_room_stand_apart() -> None:
    arena = load_scenario("robocup_arena")
    plan = floor_plan(arena.site)
    a, b = plan.robots["robot1"], plan.robots["robot2"]
    assert a.start == b.start == "gather" and a.offset != b.offset
    room = Room(id="g", polygon=plan.rooms["gather"].outline)
    cx, cy = plan.rooms["gather"].centre
    assert room.contains(cx + a.offset[0], cy + a.offset[1])
    assert room.contains(cx + b.offset[0], cy + b.offset[1])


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
