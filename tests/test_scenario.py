"""Scenario files: the shipped paper_house and the one-line errors for bad files."""

from __future__ import annotations

from pathlib import Path

import pytest

from helpers import tiny_scenario_dict, write_scenario
from onsite.errors import UsageError
from onsite.scenario import builtin_scenarios, load_scenario

HARD = {"plate", "coffee", "towel", "penguin_doll", "sheep_doll", "pudding_box", "fruits_juice",
        "tooth_paste", "car_toy", "airplane_toy", "cracker_box", "chips_bag", "cup", "banana"}


def test_paper_house_matches_the_paper() -> None:
    s = load_scenario("paper_house")
    assert s.zones["1F"].rooms == ["entrance", "dining", "living_room", "office_room", "kitchen"]
    assert s.zones["2F"].rooms == ["front_of_stairs", "corridor", "bathroom", "child_room",
                                   "parent_room"]
    assert len(s.objects) == 24
    assert {o.id for o in s.objects.values() if o.placement == "hard"} == HARD
    assert s.objects["apple"].room == "kitchen" and s.objects["banana"].room == "parent_room"
    assert s.robots_reaching("kitchen") == ["robot1"]
    assert s.robots_reaching("bathroom") == ["robot2"]
    assert "paper_house" in builtin_scenarios()


def test_room_geometry() -> None:
    kitchen = load_scenario("paper_house").rooms["kitchen"]
    assert kitchen.contains(*kitchen.centre)
    assert not kitchen.contains(0.5, 0.5)


def _error(tmp_path: Path, mutate: object) -> str:
    data = tiny_scenario_dict()
    mutate(data)  # type: ignore[operator]
    with pytest.raises(UsageError) as err:
        load_scenario(write_scenario(tmp_path, data))
    msg = str(err.value)
    assert "\n" not in msg and "s.yaml" in msg
    return msg


def test_unknown_room_in_a_door(tmp_path: Path) -> None:
    msg = _error(tmp_path, lambda d: d["zones"][0]["doors"].append(["a_hall", "attic"]))
    assert "attic" in msg and "doors" in msg


def test_robot_in_no_zone(tmp_path: Path) -> None:
    msg = _error(tmp_path, lambda d: d["robots"][0].update(zone="C"))
    assert "unknown zone 'C'" in msg


def test_duplicate_object_ids(tmp_path: Path) -> None:
    msg = _error(tmp_path, lambda d: d["objects"].append(d["objects"][0]))
    assert "duplicate id 'apple'" in msg


def test_object_in_a_missing_room(tmp_path: Path) -> None:
    msg = _error(tmp_path, lambda d: d["objects"][0].update(room="garage"))
    assert "garage" in msg


def test_unknown_field_names_its_place(tmp_path: Path) -> None:
    msg = _error(tmp_path, lambda d: d["robots"][0].update(colour="red"))
    assert "robots.0.colour" in msg


def test_bad_yaml_names_the_line(tmp_path: Path) -> None:
    path = tmp_path / "bad.yaml"
    path.write_text("name: x\nzones: [\n  - id: A\n")
    with pytest.raises(UsageError, match=r"bad.yaml:\d+: not valid YAML"):
        load_scenario(path)


def test_unknown_scenario_name_lists_the_known() -> None:
    with pytest.raises(UsageError, match="paper_house"):
        load_scenario("no_such_house")


def test_shared_room_across_zones(tmp_path: Path) -> None:
    data = tiny_scenario_dict()
    data["zones"][1]["rooms"].append("a_hall")
    data["zones"][1]["doors"].append(["b_hall", "a_hall"])
    s = load_scenario(write_scenario(tmp_path, data))
    assert s.zones_holding("a_hall") == ["A", "B"]
    assert s.robots_reaching("a_hall") == ["r1", "r2"]
