"""A robot's own map: a ROS map_server occupancy grid (its YAML and a PGM or PNG image).

The YAML names the ``image`` (relative to the YAML), its ``resolution`` (m per cell), the
``origin`` of its lower-left cell ``[x, y, yaw]`` and how grey levels read: with ``negate: 0`` a
cell's occupancy is ``(255 - p) / 255``; above ``occupied_thresh`` it is occupied, below
``free_thresh`` free, else unknown (map_server's trinary mode). Row 0 of the image is the map's
top (largest y). onsite reads it to put each place's goal on free space with a clearance and to
name a place that lies in a wall or outside what the robot has mapped.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from enum import IntEnum
from pathlib import Path
from typing import Annotated

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict, Field, ValidationError
from scipy import ndimage

from onsite import limits
from onsite.core.numbers import Angle
from onsite.errors import UsageError, first_problem
from onsite.limits import StrictCoordinate

MAX_MAP_YAML_BYTES = 100_000
"""The largest map YAML read (map_saver writes a few hundred bytes)."""
MAX_MAP_BYTES = 64 * 1024 * 1024
"""The largest map image read (a 8,000 x 8,000 cell grid)."""
MAX_CELLS = 64_000_000


class Cell(IntEnum):
    """What a map cell holds."""

    FREE = 0
    UNKNOWN = 1
    OCCUPIED = 2


class MapFile(BaseModel):
    """map_server's YAML, as written by map_saver."""

    model_config = ConfigDict(extra="ignore", frozen=True)

    image: str = Field(min_length=1, max_length=4096)
    resolution: Annotated[float, Field(gt=0.0, le=100.0, allow_inf_nan=False, strict=True)]
    origin: tuple[StrictCoordinate, StrictCoordinate, Angle]
    negate: Annotated[int, Field(ge=0, le=1, strict=True)] = 0
    occupied_thresh: Annotated[float, Field(gt=0.0, le=1.0, allow_inf_nan=False, strict=True)] = 0.65
    free_thresh: Annotated[float, Field(ge=0.0, lt=1.0, allow_inf_nan=False, strict=True)] = 0.196
    mode: str = Field(default="trinary", max_length=40)


@dataclass(frozen=True)
class OccupancyMap:
    """An occupancy grid: ``cells[row, col]`` (row 0 at the bottom, i.e. smallest y), its
    resolution (m) and origin (x, y, yaw of cell (0, 0)'s outer corner)."""

    cells: NDArray[np.uint8]
    resolution: float
    origin: tuple[float, float, float]
    source: str = ""
    _kept: dict[float, tuple[NDArray[np.bool_], NDArray[np.intp], NDArray[np.intp]]] = field(
        default_factory=dict, compare=False, repr=False)

    @property
    def shape(self) -> tuple[int, int]:
        rows, cols = self.cells.shape
        return int(rows), int(cols)

    def extent(self) -> tuple[float, float, float, float]:
        """``(x0, x1, y0, y1)`` of the grid in the map frame (its yaw aside), for drawing."""
        x0, y0, _ = self.origin
        rows, cols = self.shape
        return x0, x0 + cols * self.resolution, y0, y0 + rows * self.resolution

    def cell_of(self, x: float, y: float) -> tuple[int, int] | None:
        """The (row, col) of the point (x, y), or None outside the grid."""
        ox, oy, yaw = self.origin
        dx, dy = x - ox, y - oy
        c, s = math.cos(-yaw), math.sin(-yaw)
        u, v = c * dx - s * dy, s * dx + c * dy
        col, row = math.floor(u / self.resolution), math.floor(v / self.resolution)
        rows, cols = self.shape
        return (row, col) if 0 <= row < rows and 0 <= col < cols else None

    def point_of(self, row: int, col: int) -> tuple[float, float]:
        """The centre of a cell in the map frame."""
        ox, oy, yaw = self.origin
        u, v = (col + 0.5) * self.resolution, (row + 0.5) * self.resolution
        return ox + math.cos(yaw) * u - math.sin(yaw) * v, oy + math.sin(yaw) * u + math.cos(yaw) * v

    def at(self, x: float, y: float) -> Cell:
        """What the map holds at (x, y): outside the grid is unknown."""
        cell = self.cell_of(x, y)
        return Cell.UNKNOWN if cell is None else Cell(int(self.cells[cell]))

    def nearest_free(self, x: float, y: float, clearance: float = 0.0) -> tuple[float, float] | None:
        """The centre of the free cell nearest (x, y) that is at least ``clearance`` m from any
        occupied or unknown cell; None when the map has none. One distance transform per
        clearance (kept), then a look-up in a window around the point."""
        ok, near_rows, near_cols = self._nearest(clearance)
        if not ok.any():
            return None
        ox, oy, yaw = self.origin
        c, s = math.cos(-yaw), math.sin(-yaw)
        u = (c * (x - ox) - s * (y - oy)) / self.resolution  # in cells
        v = (s * (x - ox) + c * (y - oy)) / self.resolution
        cell = self.cell_of(x, y)
        if cell is None:  # off the grid: every clear cell is a candidate
            rows, cols = np.nonzero(ok)
        else:  # the clear cell nearest the cell's centre, and any as near to the point itself
            row, col = cell
            r, q = int(near_rows[row, col]), int(near_cols[row, col])
            reach = math.ceil(math.hypot(r + 0.5 - v, q + 0.5 - u)) + 1
            top, left = max(row - reach, 0), max(col - reach, 0)
            rows, cols = np.nonzero(ok[top:row + reach + 1, left:col + reach + 1])
            rows, cols = rows + top, cols + left
        best = int(np.argmin((cols + 0.5 - u) ** 2 + (rows + 0.5 - v) ** 2))
        return self.point_of(int(rows[best]), int(cols[best]))

    def _nearest(self, clearance: float) -> tuple[NDArray[np.bool_], NDArray[np.intp], NDArray[np.intp]]:
        """The clear cells at ``clearance`` and, for every cell, the row and column of the clear
        cell nearest its centre (computed once per clearance)."""
        key = round(clearance, 9)
        if key not in self._kept:
            ok = self._clear(clearance)
            if ok.any():
                _, (rows, cols) = ndimage.distance_transform_edt(~ok, return_indices=True)
            else:
                rows = cols = np.zeros(ok.shape, dtype=np.intp)
            self._kept[key] = (ok, np.asarray(rows, dtype=np.intp), np.asarray(cols, dtype=np.intp))
        return self._kept[key]

    def _clear(self, clearance: float) -> NDArray[np.bool_]:
        """Free cells whose centre is at least ``clearance`` m from the edge of every cell that
        is not free."""
        free: NDArray[np.bool_] = np.equal(self.cells, int(Cell.FREE))
        if clearance <= 0:
            return free
        distance = np.asarray(ndimage.distance_transform_edt(free), dtype=np.float64)
        clear: NDArray[np.bool_] = (distance - 0.5) * self.resolution >= clearance - 1e-9
        return clear


def load_map(path: Path) -> OccupancyMap:
    """Read a map_server map (its YAML); anything wrong with it is one line."""
    try:
        text = limits.read_text_file(path, "map file", MAX_MAP_YAML_BYTES)
        data = limits.parse_yaml(text, str(path))
    except UsageError as err:
        raise UsageError(str(err), param="map") from err
    if not isinstance(data, dict):
        raise UsageError(f"map {path}: a map is map_server's YAML mapping (image, resolution, "
                         "origin, ...)", param="map")
    try:
        limits.check_shape(data, str(path))
        spec = MapFile.model_validate(data)
    except ValidationError as err:
        where, what = first_problem(err)
        raise UsageError(f"map {path}: {where}: {what}", param="map") from err
    except UsageError as err:
        raise UsageError(str(err), param="map") from err
    if spec.free_thresh >= spec.occupied_thresh:
        raise UsageError(f"map {path}: free_thresh must be below occupied_thresh", param="map")
    if spec.mode != "trinary":
        raise UsageError(f"map {path}: mode {spec.mode!r}: onsite reads trinary maps", param="map")
    image = (path.parent / spec.image) if not Path(spec.image).is_absolute() else Path(spec.image)
    grey = _read_image(image, path)
    occupancy = grey / 255.0 if spec.negate else (255.0 - grey) / 255.0
    cells = np.full(grey.shape, Cell.UNKNOWN, dtype=np.uint8)
    cells[occupancy > spec.occupied_thresh] = Cell.OCCUPIED
    cells[occupancy < spec.free_thresh] = Cell.FREE
    return OccupancyMap(cells=np.flipud(cells).copy(), resolution=spec.resolution,
                        origin=spec.origin, source=str(path))


def _read_image(image: Path, yaml_path: Path) -> NDArray[np.float64]:
    """The image's grey levels (0-255), row 0 at the top; PGM (P5, P2) natively, PNG with
    Pillow."""
    try:
        size = image.stat().st_size
    except OSError as err:
        raise UsageError(f"map {yaml_path}: its image {image} cannot be read ({err.strerror})",
                         param="map") from err
    if size > MAX_MAP_BYTES:
        raise UsageError(f"map {yaml_path}: its image is {size} bytes, more than "
                         f"{MAX_MAP_BYTES}", param="map")
    raw = image.read_bytes()
    if raw[:2] in (b"P5", b"P2"):
        return _pgm(raw, yaml_path)
    return _pillow(image, yaml_path)


def _pgm(raw: bytes, yaml_path: Path) -> NDArray[np.float64]:
    """A PGM image's grey levels, scaled to 0-255."""
    fields: list[bytes] = []
    pos = 2
    while len(fields) < 3:
        while pos < len(raw) and raw[pos:pos + 1].isspace():
            pos += 1
        if raw[pos:pos + 1] == b"#":
            pos = raw.find(b"\n", pos) + 1 or len(raw)
            continue
        end = pos
        while end < len(raw) and not raw[end:end + 1].isspace():
            end += 1
        if end == pos:
            raise UsageError(f"map {yaml_path}: its PGM image is truncated", param="map")
        fields.append(raw[pos:end])
        pos = end
    try:
        width, height, top = (int(f) for f in fields)
    except ValueError as err:
        raise UsageError(f"map {yaml_path}: its PGM header is not three numbers", param="map") from err
    if not (width > 0 and height > 0 and width * height <= MAX_CELLS and 0 < top < 65536):
        raise UsageError(f"map {yaml_path}: a PGM of {width} x {height}, maximum {top}, is not "
                         "a map onsite reads", param="map")
    if raw[:2] == b"P2":
        values = np.array(raw[pos:].split()[:width * height], dtype=np.float64)
    else:
        dtype = np.dtype(">u2") if top > 255 else np.dtype(np.uint8)
        body = raw[pos + 1:pos + 1 + width * height * dtype.itemsize]
        values = np.frombuffer(body, dtype=dtype).astype(np.float64)
    if values.size != width * height:
        raise UsageError(f"map {yaml_path}: its PGM image is truncated ({values.size} of "
                         f"{width * height} cells)", param="map")
    return values.reshape(height, width) * (255.0 / top)


def _pillow(image: Path, yaml_path: Path) -> NDArray[np.float64]:
    """A PNG (or other) image's grey levels, read with Pillow."""
    try:
        from PIL import Image
    except ModuleNotFoundError as err:
        raise UsageError(f"map {yaml_path}: a map image other than PGM needs Pillow: pip install "
                         "'onsite[viz]'", param="map") from err
    Image.MAX_IMAGE_PIXELS = MAX_CELLS
    try:
        with Image.open(image) as img:
            return np.asarray(img.convert("L"), dtype=np.float64)
    except Exception as err:  # Pillow raises many kinds for a bad file
        raise UsageError(f"map {yaml_path}: its image {image.name} cannot be read "
                         f"({err.__class__.__name__})", param="map") from err


def known_part(grid: OccupancyMap) -> OccupancyMap:
    """The grid cropped to the box of its free and occupied cells (map_saver leaves wide unknown
    margins); a grid with none of them is returned as it is."""
    rows, cols = np.nonzero(grid.cells != int(Cell.UNKNOWN))
    if rows.size == 0:
        return grid
    r0, r1, c0, c1 = int(rows.min()), int(rows.max()) + 1, int(cols.min()), int(cols.max()) + 1
    if (r0, c0, r1, c1) == (0, 0, *grid.shape):
        return grid
    ox, oy, yaw = grid.origin
    u, v = c0 * grid.resolution, r0 * grid.resolution  # the kept part's outer corner
    x, y = ox + math.cos(yaw) * u - math.sin(yaw) * v, oy + math.sin(yaw) * u + math.cos(yaw) * v
    return OccupancyMap(cells=grid.cells[r0:r1, c0:c1].copy(), resolution=grid.resolution,
                        origin=(x, y, yaw), source=grid.source)


def coarsening(shape: tuple[int, int], max_cells: int) -> int:
    """The smallest whole factor that brings a grid of ``shape`` to at most ``max_cells`` cells."""
    rows, cols = shape
    factor = max(1, math.ceil(math.sqrt(rows * cols / max_cells)))
    while math.ceil(rows / factor) * math.ceil(cols / factor) > max_cells:
        factor += 1
    return factor


def coarser(grid: OccupancyMap, max_cells: int) -> tuple[OccupancyMap, int]:
    """The grid in blocks of ``factor`` x ``factor`` cells so that it has at most ``max_cells``,
    and the factor (1: unchanged). A block is occupied if any of its cells is (walls stay
    drawn), else free if any is, else unknown; the origin stays."""
    factor = coarsening(grid.shape, max_cells)
    if factor == 1:
        return grid, 1
    rows, cols = grid.shape
    tall, wide = math.ceil(rows / factor) * factor, math.ceil(cols / factor) * factor
    padded = np.full((tall, wide), int(Cell.UNKNOWN), dtype=np.uint8)
    padded[:rows, :cols] = grid.cells
    blocks = padded.reshape(tall // factor, factor, wide // factor, factor)
    occupied = (blocks == int(Cell.OCCUPIED)).any(axis=(1, 3))
    free = (blocks == int(Cell.FREE)).any(axis=(1, 3))
    cells = np.full(occupied.shape, int(Cell.UNKNOWN), dtype=np.uint8)
    cells[free] = int(Cell.FREE)
    cells[occupied] = int(Cell.OCCUPIED)
    return OccupancyMap(cells=cells, resolution=grid.resolution * factor, origin=grid.origin,
                        source=grid.source), factor
