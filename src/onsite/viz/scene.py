"""Foxglove scene entities for the floor plan, the robots, their loads and the heat layers."""

from __future__ import annotations

from itertools import pairwise

import numpy as np

from onsite.occupancy import Cell
from onsite.viz import palette
from onsite.viz.floorplan import FloorPlan, PlanRoom, Point
from onsite.viz.heading import yaw_quaternion
from onsite.viz.sdk import messages as fg
from onsite.viz.site_map import MapLayer

RGB = tuple[float, float, float]
MAP_FRAME = "map"
# Every colour means one thing, and the same as on the replay page (``onsite.viz.palette``): zones
# are pale fills, the gather room yellow, outcomes green and red, heat a grey from near white (0)
# to dark (1), and robots take the page's colours, none of those.
ZONE_COLOURS: list[RGB] = [(0.55, 0.70, 0.90), (0.60, 0.85, 0.60), (0.95, 0.75, 0.55),
                           (0.85, 0.80, 0.65)]
GATHER_COLOUR: RGB = (0.98, 0.85, 0.35)


def unit(hex_colour: str) -> RGB:
    """``#rrggbb`` as Foxglove's 0-1 channels."""
    r, g, b = palette.rgb(hex_colour)
    return r / 255, g / 255, b / 255


OUTCOME_COLOURS: dict[str, RGB] = {k: unit(v) for k, v in palette.OUTCOME_COLOURS.items()}
"""The outcome colours of the page's timeline: reserved, no robot takes them."""
HEAT_STOPS: list[tuple[float, RGB]] = [(0.0, (0.96, 0.96, 0.96)), (1.0, (0.28, 0.28, 0.28))]
"""P(place | object) as a grey, as on the page: near white for 0 (no zone's fill), dark for 1."""
ROBOT_COLOURS: list[RGB] = [unit(c) for c in palette.ROBOT_COLOURS]
"""Robot identities, the page's: a robot has one colour in both views."""
LOAD_COLOUR: RGB = (0.76, 0.60, 0.42)


def stamp(t: float) -> fg.Timestamp:
    """A message timestamp for ``t`` seconds (since the epoch, or since a simulated run began)."""
    ns = round(t * 1e9)
    return fg.Timestamp(ns // 1_000_000_000, ns % 1_000_000_000)


def colour(rgb: RGB, a: float = 1.0) -> fg.Color:
    return fg.Color(r=rgb[0], g=rgb[1], b=rgb[2], a=a)


def heat(p: float) -> RGB:
    """A probability as a colour, linear between the ``HEAT_STOPS`` (clamped to [0, 1])."""
    p = min(max(p, 0.0), 1.0)
    for (p0, c0), (p1, c1) in pairwise(HEAT_STOPS):
        if p <= p1:
            u = (p - p0) / (p1 - p0)
            return c0[0] + (c1[0] - c0[0]) * u, c0[1] + (c1[1] - c0[1]) * u, c0[2] + (c1[2] - c0[2]) * u
    return HEAT_STOPS[-1][1]


def pose(x: float, y: float, z: float = 0.0) -> fg.Pose:
    return fg.Pose(position=fg.Vector3(x=x, y=y, z=z), orientation=fg.Quaternion(x=0, y=0, z=0, w=1))


def _fan(outline: list[Point], z: float) -> list[fg.Point3]:
    """Triangles covering a convex outline, as a flat list of corners."""
    p0 = outline[0]
    pts = []
    for a, b in pairwise(outline[1:]):
        pts += [fg.Point3(x=p[0], y=p[1], z=z) for p in (p0, a, b)]
    return pts


def text(label: str, x: float, y: float, z: float, size: float = 14.0) -> fg.TextPrimitive:
    return fg.TextPrimitive(pose=pose(x, y, z), billboard=True, font_size=size, scale_invariant=True,
                            color=colour((0.1, 0.1, 0.1)), text=label)


def room_entity(room: PlanRoom, zone_index: int, t: float) -> fg.SceneEntity:
    """A room: a filled outline, its walls and its name."""
    fill = GATHER_COLOUR if room.gather else ZONE_COLOURS[zone_index % len(ZONE_COLOURS)]
    walls = [fg.Point3(x=x, y=y, z=0.01) for x, y in room.outline]
    label = f"{room.id} (gather)" if room.gather else room.id
    return fg.SceneEntity(
        timestamp=stamp(t), frame_id=MAP_FRAME, id=f"room/{room.id}",
        triangles=[fg.TriangleListPrimitive(points=_fan(room.outline, 0.0), color=colour(fill, 0.5))],
        lines=[fg.LinePrimitive(type=fg.LinePrimitiveLineType.LineLoop, thickness=0.05, points=walls,
                                color=colour((0.2, 0.2, 0.2)))],
        texts=[text(label, room.centre[0], room.centre[1], 0.3)],
    )


def floor_entities(plan: FloorPlan, t: float = 0.0) -> list[fg.SceneEntity]:
    """Every room and door of the plan."""
    zone_index = {z: i for i, z in enumerate(plan.zones)}
    out = [room_entity(r, zone_index[r.zones[0]] if r.zones else 0, t) for r in plan.rooms.values()]
    for d in plan.doors:
        out.append(fg.SceneEntity(
            timestamp=stamp(t), frame_id=MAP_FRAME, id=f"door/{d.zone}/{d.a}/{d.b}",
            cubes=[fg.CubePrimitive(pose=pose(d.at[0], d.at[1], 0.02),
                                    size=fg.Vector3(x=0.5, y=0.5, z=0.04),
                                    color=colour((0.45, 0.30, 0.15)))],
        ))
    return out


def robot_colour(index: int) -> RGB:
    """The identity colour of the ``index``-th robot of the site."""
    return ROBOT_COLOURS[index % len(ROBOT_COLOURS)]


def robot_entity(robot: str, index: int, t: float = 0.0) -> fg.SceneEntity:
    """A robot body drawn in its own frame (moved and turned by its transforms), with an arrow
    along its +x axis showing which way it faces."""
    rgb = robot_colour(index)
    return fg.SceneEntity(
        timestamp=stamp(t), frame_id=robot, id=f"robot/{robot}", frame_locked=True,
        cylinders=[fg.CylinderPrimitive(pose=pose(0, 0, 0.3), size=fg.Vector3(x=0.5, y=0.5, z=0.6),
                                        bottom_scale=1.0, top_scale=1.0, color=colour(rgb))],
        arrows=[fg.ArrowPrimitive(pose=pose(0.0, 0.0, 0.62), shaft_length=0.3, shaft_diameter=0.08,
                                  head_length=0.15, head_diameter=0.18, color=colour(rgb))],
        texts=[text(robot, 0.0, 0.0, 0.9)],
    )


def load_entity(robot: str, objects: list[str], t: float) -> fg.SceneEntity:
    """What a robot carries (every object of its load), drawn on top of it."""
    return fg.SceneEntity(
        timestamp=stamp(t), frame_id=robot, id=f"carry/{robot}", frame_locked=True,
        cubes=[fg.CubePrimitive(pose=pose(0, 0, 0.7), size=fg.Vector3(x=0.25, y=0.25, z=0.2),
                                color=colour(LOAD_COLOUR))],
        texts=[text(", ".join(objects), 0.0, 0.0, 1.2, 12.0)],
    )


def heat_entity(robot: str, place: str, room: PlanRoom, p: float, t: float = 0.0) -> fg.SceneEntity:
    """One place of a robot's knowledge over its room, coloured by P(place | object)."""
    x, y = room.centre
    return fg.SceneEntity(
        timestamp=stamp(t), frame_id=MAP_FRAME, id=f"heat/{robot}/{place}",
        triangles=[fg.TriangleListPrimitive(points=_fan(room.outline, 0.05), color=colour(heat(p), 0.8))],
        texts=[text(f"{place} {p:.2f}", x, y - 0.5, 0.4, 12.0)],
    )


def note_entity(robot: str, label: str, at: Point, t: float = 0.0) -> fg.SceneEntity:
    """A text note on the map (e.g. that a robot has never seen the object)."""
    return fg.SceneEntity(timestamp=stamp(t), frame_id=MAP_FRAME, id=f"heat/{robot}/note",
                          texts=[text(label, at[0], at[1], 0.5, 12.0)])


MAP_Z = -0.01
"""The map's height: just under the rooms' fills, which are see-through."""
OCCUPANCY = {Cell.FREE: 0, Cell.OCCUPIED: 100, Cell.UNKNOWN: -1}
"""A cell's ``occupancy`` field, as nav_msgs/OccupancyGrid says it (-1: unknown)."""
GRID_FIELDS = (("red", 0), ("green", 1), ("blue", 2), ("alpha", 3), ("occupancy", 4))
CELL_BYTES = 5


def grid_data(layer: MapLayer) -> bytes:
    """Each cell as red, green, blue, alpha (the page's map colours) and its occupancy (int8)."""
    table = np.zeros((len(Cell), CELL_BYTES), dtype=np.uint8)
    for cell in Cell:
        table[cell, :3] = palette.rgb(palette.MAP_COLOURS[cell.name.lower()])
        table[cell, 3] = 255
        table[cell, 4] = OCCUPANCY[cell] & 0xFF
    return table[layer.indices()].tobytes()


def map_grid(layer: MapLayer, t: float = 0.0) -> fg.Grid:
    """The robots' map as a Foxglove grid in the ``map`` frame: row 0 at its origin (smallest
    y), coloured by its RGBA fields, with an ``occupancy`` field (0 free, 100 occupied, -1
    unknown)."""
    ox, oy, yaw = layer.origin
    kinds = {"occupancy": fg.PackedElementFieldNumericType.Int8}
    fields = [fg.PackedElementField(name=n, offset=o,
                                    type=kinds.get(n, fg.PackedElementFieldNumericType.Uint8))
              for n, o in GRID_FIELDS]
    where = fg.Pose(position=fg.Vector3(x=ox, y=oy, z=MAP_Z),
                    orientation=yaw_quaternion(yaw))
    return fg.Grid(timestamp=stamp(t), frame_id=MAP_FRAME, pose=where, column_count=layer.cols,
                   cell_size=fg.Vector2(x=layer.resolution, y=layer.resolution),
                   row_stride=layer.cols * CELL_BYTES, cell_stride=CELL_BYTES, fields=fields,
                   data=grid_data(layer))
