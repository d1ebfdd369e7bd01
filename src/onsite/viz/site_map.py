"""The robots' own map in the viewers: a map_server occupancy grid under the rooms they report.

The grid is cropped to what was mapped (its free and occupied cells) and coarsened to at most
``MAX_VIEW_CELLS`` cells, so a page or a recording stays bounded whatever the map's size. It is
drawn in the robots' map frame, which is the site's frame (the plan then keeps every room where
the site puts it: see ``onsite.viz.floorplan.floor_plan``).
"""

from __future__ import annotations

import base64
import math
import struct
import zlib
from pathlib import Path

import numpy as np
from numpy.typing import NDArray
from pydantic import BaseModel, ConfigDict

from onsite.occupancy import Cell, OccupancyMap, coarser, known_part
from onsite.viz.floorplan import Point
from onsite.viz.palette import MAP_COLOURS, rgb

MAX_VIEW_CELLS = 512 * 512
"""Most cells of a map as a page or a recording holds it (a larger map is coarsened)."""
Box = tuple[float, float, float, float]


class MapLayer(BaseModel):
    """A map as the viewers draw it: ``cells`` row-major with row 0 at the smallest y (values of
    ``onsite.occupancy.Cell``), its cell size, the origin (x, y, yaw) of its lower-left corner
    and how much it was coarsened from the file's ``full`` (rows, cols)."""

    model_config = ConfigDict(frozen=True)

    source: str
    rows: int
    cols: int
    cells: bytes
    resolution: float
    origin: tuple[float, float, float]
    factor: int
    full: tuple[int, int]

    @property
    def size(self) -> tuple[float, float]:
        """Width and height in metres."""
        return self.cols * self.resolution, self.rows * self.resolution

    def corners(self) -> list[Point]:
        """The grid's four corners in the map frame, from its origin, counter-clockwise."""
        ox, oy, yaw = self.origin
        w, h = self.size
        c, s = math.cos(yaw), math.sin(yaw)
        return [(ox + c * u - s * v, oy + s * u + c * v) for u, v in ((0, 0), (w, 0), (w, h), (0, h))]

    def bounds(self) -> Box:
        """The box holding the grid (turned by its yaw)."""
        points = self.corners()
        xs, ys = [p[0] for p in points], [p[1] for p in points]
        return min(xs), min(ys), max(xs), max(ys)

    def indices(self) -> NDArray[np.uint8]:
        """The cells as a (rows, cols) array, row 0 at the smallest y."""
        return np.frombuffer(self.cells, dtype=np.uint8).reshape(self.rows, self.cols)


def map_layer(grid: OccupancyMap, max_cells: int = MAX_VIEW_CELLS) -> MapLayer:
    """The map ready to draw: cropped to what was mapped, at most ``max_cells`` cells."""
    full = grid.shape
    small, factor = coarser(known_part(grid), max_cells)
    rows, cols = small.shape
    return MapLayer(source=Path(grid.source).name, rows=rows, cols=cols,
                    cells=np.ascontiguousarray(small.cells, dtype=np.uint8).tobytes(),
                    resolution=small.resolution, origin=small.origin, factor=factor, full=full)


def union(a: Box, b: Box) -> Box:
    """The box holding both boxes."""
    return min(a[0], b[0]), min(a[1], b[1]), max(a[2], b[2]), max(a[3], b[3])


def png(layer: MapLayer) -> bytes:
    """The grid as a palette PNG in ``MAP_COLOURS``, row 0 of the image its top (largest y)."""
    top_first = np.flipud(layer.indices())
    rows = np.hstack([np.zeros((layer.rows, 1), dtype=np.uint8), top_first])  # filter 0 per row
    colours = b"".join(bytes(rgb(MAP_COLOURS[c.name.lower()])) for c in Cell)
    header = struct.pack(">IIBBBBB", layer.cols, layer.rows, 8, 3, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + _chunk(b"IHDR", header) + _chunk(b"PLTE", colours)
            + _chunk(b"IDAT", zlib.compress(rows.tobytes(), 9)) + _chunk(b"IEND", b""))


def _chunk(kind: bytes, data: bytes) -> bytes:
    return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))


def page_map(layer: MapLayer) -> dict[str, object]:
    """The map as the page's script draws it: an image, where it goes and what it is."""
    w, h = layer.size
    uri = "data:image/png;base64," + base64.b64encode(png(layer)).decode("ascii")
    return {"image": uri, "origin": list(layer.origin), "width": w, "height": h,
            "cells": [layer.rows, layer.cols], "resolution": layer.resolution,
            "factor": layer.factor, "full": list(layer.full), "source": layer.source,
            "colours": MAP_COLOURS}
