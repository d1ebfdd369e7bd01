"""The robots' own map (map_server YAML + PGM) on the replay page and in the recording: drawn in
world coordinates the right way up, under the rooms, cropped and coarsened to a bounded size."""

from __future__ import annotations

import base64
import math
import struct
import zlib
from pathlib import Path
from typing import Any

import numpy as np
import pytest

from helpers import cli_one_line_error
from onsite.knowledge import KnowledgeSet
from onsite.occupancy import Cell, OccupancyMap, coarser, known_part, load_map
from onsite.pipeline import RunResult
from onsite.scenario import Scenario
from onsite.viz import Replay, build_replay, render_page
from onsite.viz.follow import LiveRun
from onsite.viz.palette import MAP_COLOURS, rgb
from onsite.viz.record import write_mcap
from onsite.viz.site_map import MAX_VIEW_CELLS, map_layer
from viz.mcap_read import read_mcap
from viz.test_page import page_json

FREE, UNKNOWN, WALL = 254, 205, 0  # map_saver's grey levels
ROWS, COLS, RESOLUTION, ORIGIN = 56, 60, 0.25, (-1.0, -2.0)
MARGIN = 3  # unmapped cells all round, which the viewers crop
WALL_AT = (5.125, 6.625)  # the centre of the one wall cell inside the house
BESIDE = (5.625, 6.625)  # two cells to its right: free
MIRRORED = (5.125, ORIGIN[1] + ROWS * RESOLUTION - (WALL_AT[1] - ORIGIN[1]))  # upside down: free


def _image() -> np.ndarray:
    """The map's grey levels, row 0 at the top: free space walled round inside an unmapped
    margin, and one wall cell at ``WALL_AT``."""
    img = np.full((ROWS, COLS), UNKNOWN, dtype=np.uint8)
    inner = slice(MARGIN, -MARGIN)
    img[inner, inner] = WALL
    img[MARGIN + 1:-MARGIN - 1, MARGIN + 1:-MARGIN - 1] = FREE
    col = math.floor((WALL_AT[0] - ORIGIN[0]) / RESOLUTION)
    row = ROWS - 1 - math.floor((WALL_AT[1] - ORIGIN[1]) / RESOLUTION)
    img[row, col] = WALL
    return img


def write_house_map(folder: Path) -> Path:
    """The map's YAML and PGM, as map_saver writes them, in ``folder``; the YAML's path."""
    img = _image()
    (folder / "house.pgm").write_bytes(b"P5\n%d %d\n255\n" % (COLS, ROWS) + img.tobytes())
    yaml_path = folder / "house.yaml"
    yaml_path.write_text(f"image: house.pgm\nresolution: {RESOLUTION}\norigin: [{ORIGIN[0]}, "
                         f"{ORIGIN[1]}, 0.0]\nnegate: 0\noccupied_thresh: 0.65\nfree_thresh: 0.196\n")
    return yaml_path


@pytest.fixture(scope="module")
def map_yaml(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return write_house_map(tmp_path_factory.mktemp("map"))


@pytest.fixture(scope="module")
def on_map(run: RunResult, house: Scenario, tables: KnowledgeSet, map_yaml: Path) -> Replay:
    return build_replay(run, house.site, tables, grid=load_map(map_yaml))


def _png_cells(uri: str) -> tuple[np.ndarray, list[tuple[int, int, int]]]:
    """A page's palette PNG (filter 0 on every row) as indices, row 0 its top, and its palette."""
    raw = base64.b64decode(uri.removeprefix("data:image/png;base64,"))
    assert raw[:8] == b"\x89PNG\r\n\x1a\n"
    chunks, pos = {}, 8
    while pos < len(raw):
        (size,), kind = struct.unpack(">I", raw[pos:pos + 4]), raw[pos + 4:pos + 8]
        chunks[kind] = raw[pos + 8:pos + 8 + size]
        pos += 12 + size
    width, height = struct.unpack(">II", chunks[b"IHDR"][:8])
    rows = np.frombuffer(zlib.decompress(chunks[b"IDAT"]), dtype=np.uint8).reshape(height, width + 1)
    assert not rows[:, 0].any()
    plte = chunks[b"PLTE"]
    return rows[:, 1:], [tuple(plte[i:i + 3]) for i in range(0, len(plte), 3)]  # type: ignore[misc]


def page_cell(data: Any, x: float, y: float, box: dict[str, float] | None = None) -> str | None:
    """What the page draws at world (x, y): the plan's transform (SVG y = Y1 + Y0 - y), then the
    map image's box in SVG units (the script's, or ``box`` as a browser measured it)."""
    m, (_, y0, _, y1) = data["map"], data["bounds"]
    ox, oy, yaw = m["origin"]
    assert yaw == 0.0
    box = box or {"x": ox, "y": y1 + y0 - oy - m["height"], "width": m["width"], "height": m["height"]}
    cells, colours = _png_cells(m["image"])
    u, v = (x - box["x"]) / box["width"], ((y1 + y0 - y) - box["y"]) / box["height"]
    if not (0 <= u < 1 and 0 <= v < 1):
        return None
    colour = colours[int(cells[int(v * cells.shape[0]), int(u * cells.shape[1])])]
    return {rgb(c): name for name, c in MAP_COLOURS.items()}[colour]


def test_the_page_draws_the_map_in_world_coordinates_the_right_way_up(on_map: Replay) -> None:
    data = page_json(render_page(on_map))
    assert page_cell(data, *WALL_AT) == "occupied"
    assert page_cell(data, *BESIDE) == "free" and page_cell(data, *MIRRORED) == "free"
    m = data["map"]
    assert m["cells"] == [ROWS - 2 * MARGIN, COLS - 2 * MARGIN] and m["factor"] == 1  # cropped
    assert page_cell(data, ORIGIN[0] + 0.1, ORIGIN[1] + 0.1) is None  # the unmapped margin
    x0, y0, x1, _ = data["bounds"]
    assert (x0, y0) == pytest.approx((ORIGIN[0] + MARGIN * RESOLUTION, ORIGIN[1] + MARGIN * RESOLUTION))
    assert x1 >= max(x for r in data["rooms"] for x, _ in r["outline"])
    assert m["source"] == "house.yaml"


def test_the_rooms_keep_their_own_coordinates_on_the_map(on_map: Replay, replay: Replay) -> None:
    shifted = {r.shift for r in replay.plan.rooms.values()}
    assert len(shifted) > 1  # without a map the house's two floors are laid side by side
    assert {r.shift for r in on_map.plan.rooms.values()} == {(0.0, 0.0)}
    data = page_json(render_page(replay))
    assert data["map"] is None and data["bounds"] == list(replay.plan.bounds)


def test_the_recording_carries_the_map_as_a_grid(on_map: Replay, tmp_path: Path) -> None:
    path = tmp_path / "run.mcap"
    counts = write_mcap(on_map, path)
    messages, summary = read_mcap(path)
    assert summary == counts and counts["/map"] == 1
    (grid,) = [m for m in messages if m.topic == "/map"]
    assert grid.schema == "foxglove.Grid" and grid.encoding == "protobuf"
    g = grid.message
    fields = {f.name: f.offset for f in g.fields}
    assert set(fields) == {"red", "green", "blue", "alpha", "occupancy"} and g.frame_id == "map"

    def cell(x: float, y: float) -> bytes:
        col = math.floor((x - g.pose.position.x) / g.cell_size.x)
        row = math.floor((y - g.pose.position.y) / g.cell_size.y)  # row 0 at the origin
        start = row * g.row_stride + col * g.cell_stride
        return bytes(g.data[start:start + g.cell_stride])

    wall, beside, mirrored = cell(*WALL_AT), cell(*BESIDE), cell(*MIRRORED)
    occupancy = fields["occupancy"]
    assert np.int8(wall[occupancy]) == 100 and beside[occupancy] == 0 == mirrored[occupancy]
    assert tuple(wall[fields["red"]:fields["red"] + 3]) == rgb(MAP_COLOURS["occupied"])
    assert g.column_count == COLS - 2 * MARGIN and len(g.data) == g.row_stride * (ROWS - 2 * MARGIN)


def _big(rows: int, cols: int, wall: tuple[int, int], yaw: float = 0.0) -> OccupancyMap:
    cells = np.full((rows, cols), int(Cell.FREE), dtype=np.uint8)
    cells[:5, :] = int(Cell.UNKNOWN)
    cells[wall] = int(Cell.OCCUPIED)
    return OccupancyMap(cells=cells, resolution=0.05, origin=(-3.0, 4.0, yaw), source="/x/big.yaml")


@pytest.mark.parametrize("yaw", [0.0, 0.7])
def test_cropping_and_coarsening_keep_every_cell_where_it_was(yaw: float) -> None:
    grid = _big(1100, 1000, (700, 321), yaw)
    where = grid.point_of(700, 321)
    cropped = known_part(grid)
    assert cropped.shape == (1095, 1000) and cropped.at(*where) is Cell.OCCUPIED
    small, factor = coarser(cropped, MAX_VIEW_CELLS)
    assert factor == 3 and small.cells.size <= MAX_VIEW_CELLS
    assert small.at(*where) is Cell.OCCUPIED  # a block with a wall cell is a wall
    assert small.at(*grid.point_of(900, 900)) is Cell.FREE


def test_a_large_map_is_coarsened_to_a_bounded_page(replay: Replay) -> None:
    grid = _big(2000, 2000, (1500, 40))
    grid.cells[::2, 1::2] = int(Cell.OCCUPIED)  # speckle: the least compressible kind
    layer = map_layer(grid)
    assert layer.rows * layer.cols <= MAX_VIEW_CELLS and layer.factor == 4
    assert layer.full == (2000, 2000) and layer.source == "big.yaml"
    page = render_page(replay.model_copy(update={"occupancy": layer}))
    bare = render_page(replay)
    assert len(page) - len(bare) < MAX_VIEW_CELLS * 4 / 3 + 2_000  # base64 of at most a byte a cell
    assert "coarsened" in page


def test_a_turned_map_is_bounded_by_its_turned_corners() -> None:
    layer = map_layer(OccupancyMap(cells=np.zeros((2, 4), dtype=np.uint8), resolution=1.0,
                                   origin=(1.0, 2.0, math.pi / 2)))
    corners = [c for p in layer.corners() for c in p]
    assert corners == pytest.approx([1, 2, 1, 6, -1, 6, -1, 2])  # 4 m along +y, 2 m along -x
    assert layer.bounds() == pytest.approx((-1, 2, 1, 6))


def test_onsite_view_takes_the_map(run: RunResult, map_yaml: Path, tmp_path: Path,
                                   capsys: pytest.CaptureFixture[str]) -> None:
    from onsite.cli import run_cli

    saved, page, mcap = tmp_path / "run.json", tmp_path / "run.html", tmp_path / "run.mcap"
    saved.write_text(run.model_dump_json())
    assert run_cli(["view", str(saved), "--html", str(page), "--record", str(mcap),
                    "--map", str(map_yaml)]) == 0
    assert page_cell(page_json(page.read_text()), *WALL_AT) == "occupied"
    assert read_mcap(mcap)[1]["/map"] == 1
    capsys.readouterr()
    bad = tmp_path / "bad.yaml"
    bad.write_text("image: nowhere.pgm\nresolution: 0.05\norigin: [0, 0, 0]\n")
    line = cli_one_line_error(capsys, "view", str(saved), "--html", str(tmp_path / "b.html"),
                              "--map", str(bad))
    assert "--map" in line and "nowhere.pgm" in line and not (tmp_path / "b.html").exists()


def test_a_run_followed_live_shows_the_map_from_the_start(house: Scenario, tables: KnowledgeSet,
                                                          map_yaml: Path) -> None:
    from viz.test_follow import Tapped

    channels = Tapped()
    live = LiveRun(channels, house.site, tables, clock=lambda: 5.0, grid=load_map(map_yaml))
    assert "/map" in channels.made  # advertised with the others, before any client subscribes
    (first,) = [m for m in channels.logged if m.topic == "/map"]
    assert first.time == 5.0 and type(first.message).__name__ == "Grid"
    live.refresh()  # the scene again, for a client that joins late
    assert [m.topic for m in channels.logged].count("/map") == 2
