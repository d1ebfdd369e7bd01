"""The robot's map: reading a map_server map and moving place goals onto free space.

``python benchmarks/maps.py [--size 2000] [--places 40] [--seed 0]``: a generated map of
SIZE x SIZE cells at 0.05 m (walls every 5 m, 0.1% speckle), written as PGM and read back; then
the nearest free cell at 0.3 m clearance for PLACES random points, as ``robot serve --map
--clearance 0.3`` does for each place, against the brute-force scan over every clear cell (the
method before: a distance transform and a scan per place). Prints the figures and one JSON line
with the seed, the size and the load.
"""

from __future__ import annotations

import argparse
import json
import os
import tempfile
import time
from pathlib import Path

import numpy as np

from onsite.occupancy import OccupancyMap, load_map

CLEARANCE = 0.3


def write_map(folder: Path, size: int, rng: np.random.Generator) -> Path:
    img = np.full((size, size), 254, np.uint8)
    img[::100, :] = img[:, ::100] = 0
    img[rng.random((size, size)) < 0.001] = 0
    (folder / "map.pgm").write_bytes(b"P5\n%d %d\n255\n" % (size, size) + img.tobytes())
    path = folder / "map.yaml"
    path.write_text("image: map.pgm\nresolution: 0.05\norigin: [0, 0, 0]\nnegate: 0\n"
                    "occupied_thresh: 0.65\nfree_thresh: 0.196\n")
    return path


def brute_force(grid: OccupancyMap, x: float, y: float) -> tuple[float, float]:
    """The old way: the clearance's distance transform and a scan of every clear cell."""
    ok = grid._clear(CLEARANCE)
    rows, cols = np.nonzero(ok)
    u, v = (x - grid.origin[0]) / grid.resolution, (y - grid.origin[1]) / grid.resolution
    best = int(np.argmin((cols + 0.5 - u) ** 2 + (rows + 0.5 - v) ** 2))
    return grid.point_of(int(rows[best]), int(cols[best]))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--size", type=int, default=2000)
    parser.add_argument("--places", type=int, default=40)
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    rng = np.random.default_rng(args.seed)
    with tempfile.TemporaryDirectory() as tmp:
        path = write_map(Path(tmp), args.size, rng)
        began = time.perf_counter()
        grid = load_map(path)
        read = time.perf_counter() - began
    span = args.size * 0.05
    points = rng.uniform(0, span, (args.places, 2))
    began = time.perf_counter()
    grid.nearest_free(*points[0], CLEARANCE)
    first = time.perf_counter() - began
    began = time.perf_counter()
    found = [grid.nearest_free(x, y, CLEARANCE) for x, y in points[1:]]
    per_place = (time.perf_counter() - began) / max(len(points) - 1, 1)
    sample = points[1:4]
    began = time.perf_counter()
    old = [brute_force(grid, x, y) for x, y in sample]
    old_per_place = (time.perf_counter() - began) / len(sample)
    assert old == found[:len(sample)], "the look-up and the scan disagree"
    figures = {"seed": args.seed, "cells": args.size ** 2, "resolution_m": 0.05,
               "clearance_m": CLEARANCE, "places": args.places, "read_s": round(read, 3),
               "first_place_s": round(first, 3), "per_place_ms": round(per_place * 1000, 2),
               "brute_force_per_place_ms": round(old_per_place * 1000, 1),
               "load": os.getloadavg()[0]}
    print(f"read a {args.size} x {args.size} map (PGM, {args.size ** 2 / 1e6:.1f} MB): {read:.2f} s")
    print(f"nearest free cell at {CLEARANCE} m: first place {first:.2f} s (the distance transforms), "
          f"then {per_place * 1000:.2f} ms a place; a scan per place (before): "
          f"{old_per_place * 1000:.0f} ms a place")
    print(json.dumps(figures))


if __name__ == "__main__":
    main()
