"""A robot's own map (map_server YAML + PGM/PNG): cells read the right way up, goals moved onto
free space with a clearance, places in walls named, bad maps in one line."""

from __future__ import annotations

import logging
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from helpers import cli_one_line_error
from onsite.core.skills import Pose
from onsite.errors import UsageError
from onsite.fleet.robot.robot_process import RobotOptions, on_its_map
from onsite.fleet.wire.session import Endpoints
from onsite.knowledge import Place, RobotKnowledge
from onsite.occupancy import Cell, load_map
from onsite.scenario import Scenario
from onsite.spatial_concepts.on_map import on_free_space, place_notes

FREE, UNKNOWN, WALL = 254, 205, 0  # map_saver's grey levels


def grey_room() -> np.ndarray:
    """A 4 m x 3 m room (0.1 m cells): walls all round and a 1 m wall stub on the top wall at
    x 1-2 m; an unmapped corner at the bottom right. Row 0 is the image's top."""
    img = np.full((30, 40), FREE, dtype=np.uint8)
    img[0, :] = img[-1, :] = img[:, 0] = img[:, -1] = WALL
    img[0:10, 10:20] = WALL  # the stub hangs from the top (largest y)
    img[25:29, 35:39] = UNKNOWN
    return img


def write_map(folder: Path, img: np.ndarray, image: str = "room.pgm", **extra: Any) -> Path:
    path = folder / image
    if image.endswith(".pgm"):
        path.write_bytes(b"P5\n# made by a test\n%d %d\n255\n" % (img.shape[1], img.shape[0])
                         + img.tobytes())
    else:
        from PIL import Image

        Image.fromarray(img).save(path)
    fields = {"image": image, "resolution": 0.1, "origin": [-1.0, -1.0, 0.0], "negate": 0,
              "occupied_thresh": 0.65, "free_thresh": 0.196, **extra}
    yaml_path = folder / "room.yaml"
    yaml_path.write_text("\n".join(f"{k}: {v}" for k, v in fields.items()) + "\n")
    return yaml_path


@pytest.mark.parametrize("image", ["room.pgm", "room.png"])
def test_cells_are_read_the_right_way_up(tmp_path: Path, image: str) -> None:
    grid = load_map(write_map(tmp_path, grey_room(), image))
    assert grid.shape == (30, 40) and grid.extent() == (-1.0, 3.0, -1.0, 2.0)
    assert grid.at(0.0, 0.0) is Cell.FREE
    assert grid.at(0.5, 1.5) is Cell.OCCUPIED      # the stub is at the top: large y
    assert grid.at(0.5, -0.5) is Cell.FREE         # and not at the bottom
    assert grid.at(2.7, -0.7) is Cell.UNKNOWN      # the unmapped corner, bottom right
    assert grid.at(-1.05, 0.0) is Cell.UNKNOWN     # outside the grid


def test_the_nearest_free_cell_keeps_its_clearance(tmp_path: Path) -> None:
    grid = load_map(write_map(tmp_path, grey_room()))
    x, y = grid.nearest_free(0.5, 1.5, clearance=0.3) or (np.nan, np.nan)
    assert grid.at(x, y) is Cell.FREE and y < 1.0  # out of the stub, below it
    assert abs(x - 0.5) < 0.11 and 1.0 - y >= 0.3 - 1e-9
    assert grid.nearest_free(0.5, 0.5, clearance=5.0) is None  # no cell is that clear


def _knowledge() -> RobotKnowledge:
    def place(name: str, x: float, y: float) -> Place:
        return Place(id=name, name=name, mean=[x, y], covariance=[[0.1, 0.0], [0.0, 0.1]],
                     pose=Pose(x=x, y=y, yaw=0.5))

    return RobotKnowledge(robot="rover", places=[place("desk", 0.5, 1.5), place("door", 0.5, 0.0)])


def test_a_goal_in_a_wall_is_moved_and_named(tmp_path: Path) -> None:
    grid = load_map(write_map(tmp_path, grey_room()))
    notes = place_notes(_knowledge(), grid)
    assert len(notes) == 2 and all("'desk'" in n and "occupied" in n for n in notes)
    moved, said = on_free_space(_knowledge(), grid, clearance=0.3)
    desk, door = moved.places
    assert desk.pose is not None and grid.at(desk.pose.x, desk.pose.y) is Cell.FREE
    assert desk.pose.yaw == 0.5 and desk.mean == [0.5, 1.5]  # the heading and the region kept
    assert door == _knowledge().places[1]  # already clear: untouched
    assert len(said) == 1 and "'desk'" in said[0] and "moved" in said[0]


def test_a_robot_served_with_its_map_says_what_it_moved(tmp_path: Path,
                                                        caplog: pytest.LogCaptureFixture) -> None:
    options = RobotOptions(robot="rover", scenario=None, endpoints=Endpoints(), backend="x:Y",
                           map=write_map(tmp_path, grey_room()), clearance=0.2)
    with caplog.at_level(logging.WARNING):
        moved = on_its_map(_knowledge(), options)
    assert moved.places[0].pose != _knowledge().places[0].pose
    assert sum("moved" in r.getMessage() for r in caplog.records) == 1


@pytest.mark.parametrize(("change", "message"), [
    ({"mode": "scale"}, "mode 'scale': onsite reads trinary maps"),
    ({"free_thresh": 0.7}, "free_thresh must be below occupied_thresh"),
    ({"resolution": -1}, "resolution: Input should be greater than 0"),
    ({"image": "missing.pgm"}, "its image"),
])
def test_a_bad_map_is_one_line(tmp_path: Path, change: dict[str, Any], message: str) -> None:
    path = write_map(tmp_path, grey_room(), **change)
    (tmp_path / "missing.pgm").unlink(missing_ok=True)  # named, never written
    with pytest.raises(UsageError, match=message):
        load_map(path)


def test_a_truncated_or_foreign_image_is_one_line(tmp_path: Path) -> None:
    path = write_map(tmp_path, grey_room())
    pgm = tmp_path / "room.pgm"
    pgm.write_bytes(pgm.read_bytes()[:200])
    with pytest.raises(UsageError, match="truncated"):
        load_map(path)
    pgm.write_bytes(b"not an image at all")
    with pytest.raises(UsageError, match="cannot be read"):
        load_map(path)


def test_robot_serve_with_a_bad_map_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    bad = tmp_path / "map.yaml"
    bad.write_text("[1, 2]\n")
    line = cli_one_line_error(capsys, "robot", "serve", "--robot", "robot1", "--map", str(bad))
    assert "--map" in line and "map_server's YAML mapping" in line


@pytest.mark.parametrize(("grey", "said"), [(FREE, "every learned place is on free space"),
                                            (UNKNOWN, "is on unknown space of the map")])
def test_learn_names_the_places_that_lie_off_the_free_map(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str],
        house: Scenario, grey: int, said: str) -> None:
    from helpers import run_main
    from onsite.spatial_concepts import generate_sessions, write_observations

    log = tmp_path / "robot1.jsonl"
    write_observations(generate_sessions(house, "robot1", visits=6), log)
    path = write_map(tmp_path, np.full((400, 400), grey, dtype=np.uint8), origin="[-20.0, -20.0, 0.0]")
    args = ["learn", "--observations", str(log), "--robot", "hsr", "--map", str(path), "--out",
            str(tmp_path / "k")]
    assert run_main(monkeypatch, *args) == 0
    err = capsys.readouterr().err
    assert said in err
    if grey == UNKNOWN:
        assert err.count("is on unknown space") >= 2  # every place: its centre and its goal


def test_the_knowledge_plot_draws_on_the_map(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from PIL import Image

    from helpers import run_main

    def dark_pixels(*extra: str) -> int:
        out = tmp_path / f"plot{len(extra)}.png"
        args = ["knowledge", "plot", "--knowledge", "paper_tables", "--out", str(out), *extra]
        assert run_main(monkeypatch, *args) == 0
        with Image.open(out) as img:
            return int((np.asarray(img.convert("L")) < 20).sum())

    plain, on_map = dark_pixels(), dark_pixels("--map", str(write_map(tmp_path, grey_room())))
    assert on_map > plain + 1_000  # the map's walls, drawn black under each robot's plan
