"""Knowledge files: finite numbers, probabilities in [0, 1], limits, safe file names."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from onsite import knowledge as knowledge_module
from onsite.errors import UsageError
from onsite.knowledge import file_stem, load_knowledge_file, save_knowledge
from onsite.knowledge_sets import paper_tables, resolve_knowledge
from onsite.scenario import load_scenario

SCENARIO = load_scenario("paper_house")


def _robot1() -> dict[str, Any]:
    return paper_tables()["robot1"].model_dump(mode="json")


def _error(path: Path) -> str:
    with pytest.raises(UsageError) as err:
        load_knowledge_file(path)
    message = str(err.value)
    assert "\n" not in message
    return message


@pytest.mark.parametrize(
    ("field", "value", "expected"),
    [
        ("marginal", float("nan"), "objects.apple.marginal: Input should be a finite number"),
        ("marginal", 1.5, "objects.apple.marginal: Input should be less than or equal to 1"),
        ("marginal", -0.1, "objects.apple.marginal: Input should be greater than or equal to 0"),
        ("presence", {"kitchen": float("inf")}, "objects.apple.presence.kitchen: Input should be"),
        ("presence", {"kitchen": 1.3}, "objects.apple.presence.kitchen: Input should be less"),
        ("presence", {"kitchen": -0.2}, "objects.apple.presence.kitchen: Input should be greater"),
        ("presence", {"garage": 1.0}, "'garage' is not one of the robot's places"),
    ],
)
def test_bad_numbers_name_the_robot_object_and_field(
    tmp_path: Path, field: str, value: object, expected: str
) -> None:
    data = _robot1()
    data["objects"]["apple"][field] = value
    path = tmp_path / "k.json"
    path.write_text(json.dumps(data))  # json writes NaN and Infinity, as other tools do
    message = _error(path)
    assert message.startswith(f"{path}: robot robot1: ") and expected in message


def test_non_finite_place_means_are_rejected(tmp_path: Path) -> None:
    data = _robot1()
    data["places"][0]["mean"] = [float("nan"), 1.0]
    path = tmp_path / "k.json"
    path.write_text(json.dumps(data))
    assert "places.0.mean.0" in _error(path)


@pytest.mark.parametrize(
    ("content", "expected"),
    [
        (b"\xff\xfe{}", "not UTF-8 text"),
        (b"[" * 100_000, "nested too deeply"),
        (b'{"robot": "r", "places": [], "objects": {}, "source": {"n": ' + b"9" * 5000 + b"}}",
         "not valid JSON"),
        (b"[1, 2]", "expected a knowledge object"),
    ],
)
def test_unreadable_files_are_one_line(tmp_path: Path, content: bytes, expected: str) -> None:
    path = tmp_path / "k.json"
    path.write_bytes(content)
    assert expected in _error(path)


def test_size_and_count_limits_name_the_limit(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    path = tmp_path / "k.json"
    path.write_text(json.dumps({r: k.model_dump(mode="json") for r, k in paper_tables().items()}))
    monkeypatch.setattr(knowledge_module, "MAX_FILE_BYTES", 100)
    assert "the limit is 100" in _error(path)
    monkeypatch.setattr(knowledge_module, "MAX_FILE_BYTES", 10**7)
    monkeypatch.setattr(knowledge_module, "MAX_ROBOTS", 1)
    assert "2 robots; the limit is 1" in _error(path)
    data = _robot1()
    data["places"] = data["places"] * 120
    path.write_text(json.dumps(data))
    assert "places: List should have at most 500 items" in _error(path)


def test_places_outside_the_robots_zone_are_rejected(tmp_path: Path) -> None:
    knowledge = paper_tables()
    data = knowledge["robot2"].model_dump(mode="json")
    data["places"][0]["name"] = "kitchen"  # a room of robot1's floor
    for row in data["objects"].values():
        row["presence"]["kitchen"] = row["presence"].pop("front_of_stairs")
    save_knowledge(knowledge, tmp_path)
    (tmp_path / "robot2.json").write_text(json.dumps(data))
    with pytest.raises(UsageError) as err:
        resolve_knowledge(str(tmp_path), SCENARIO)
    assert str(err.value).startswith(f"knowledge '{tmp_path}': robot robot2: places.0.name "
                                     "'kitchen' is not a room of its zone")


@pytest.mark.parametrize("name", ["../../../../escape", "a/b", ".hidden", "", "x" * 300, "\\c:d"])
def test_file_stems_stay_in_their_folder(tmp_path: Path, name: str) -> None:
    stem = file_stem(name)
    assert stem and "/" not in stem and "\\" not in stem and not stem.startswith(".")
    assert len(stem) <= 73 and (tmp_path / f"{stem}.json").parent == tmp_path
    assert file_stem("robot1") == "robot1" and file_stem("a/b") != file_stem("a_b")


def test_save_knowledge_names_files_safely_and_reports_unwritable_folders(tmp_path: Path) -> None:
    k = paper_tables()["robot1"].model_copy(update={"robot": "../up"})
    (path,) = save_knowledge({"../up": k}, tmp_path / "k")
    assert path.parent == tmp_path / "k" and load_knowledge_file(path)["../up"].robot == "../up"
    blocker = tmp_path / "file"
    blocker.write_text("")
    with pytest.raises(UsageError, match="cannot write knowledge there"):
        save_knowledge({"robot1": paper_tables()["robot1"]}, blocker / "sub")
