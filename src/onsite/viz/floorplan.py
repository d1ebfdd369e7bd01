"""The floor plan the viewers draw: rooms, doors and robots' start rooms, laid out in one frame.

Only site information is read (rooms, zones, doors, robots), never where objects are. Zones
that share no room (the floors of a house) and overlap in space are put side by side.
"""

from __future__ import annotations

import math

from pydantic import BaseModel

from onsite.site import Site

Point = tuple[float, float]
FLOOR_GAP = 2.0  # metres between floors laid side by side
ROBOT_SPREAD = 1.2  # metres between the spots of robots that may share a room
ROBOT_ROW_SPREAD = 0.8  # metres between rows of spots
SPOT_COLUMNS = 3  # spots in a row
SPOT_MARGIN = 0.5  # metres between a robot's spot and its room's walls (its radius and a gap)


class PlanRoom(BaseModel):
    """A room as drawn: its outline in the plan frame and whether it is a gather room."""

    id: str
    zones: list[str]
    outline: list[Point]
    centre: Point
    shift: Point
    gather: bool
    words: list[str]


class PlanDoor(BaseModel):
    """A door between two rooms of a zone, at the middle of their shared wall."""

    zone: str
    a: str
    b: str
    at: Point


class PlanRobot(BaseModel):
    """A robot: its zone, start room, gather room and where it stands within a room.

    ``offset`` is the robot's spot relative to a room's centre, ``reach`` the largest offset
    (per axis) of the robots on its floor: a room too small for them all shrinks every offset
    alike, so robots sharing it stay apart and inside it.
    """

    id: str
    zone: str
    start: str
    gather: str
    offset: Point
    reach: Point = (0.0, 0.0)


class FloorPlan(BaseModel):
    """Everything about the site a replay needs, in one frame (metres, y up)."""

    name: str
    rooms: dict[str, PlanRoom]
    doors: list[PlanDoor]
    zones: dict[str, list[str]]
    robots: dict[str, PlanRobot]
    bounds: tuple[float, float, float, float]

    def neighbours(self, zone: str, room: str) -> list[str]:
        """Rooms one door away from ``room`` within ``zone``."""
        return [d.b if d.a == room else d.a for d in self.doors
                if d.zone == zone and room in (d.a, d.b)]

    def door(self, zone: str, a: str, b: str) -> Point:
        """Where the door between ``a`` and ``b`` is."""
        for d in self.doors:
            if d.zone == zone and {d.a, d.b} == {a, b}:
                return d.at
        raise KeyError(f"no door between {a} and {b} in zone {zone}")

    def resolve(self, robot: str, place: str) -> str | None:
        """The room a place name means for ``robot``: a room id, else a room's unique word."""
        if place in self.rooms:
            return place
        zone_rooms = self.zones[self.robots[robot].zone]
        matches = [r for r in zone_rooms if place in self.rooms[r].words]
        return matches[0] if len(matches) == 1 else None

    def spot(self, robot: str, room: str) -> Point:
        """Where ``robot`` stands in ``room``: its own offset from the centre, inside the walls."""
        spec, plan_room = self.robots[robot], self.rooms[room]
        x0, y0, x1, y1 = _box(plan_room.outline)
        cx, cy = plan_room.centre
        fx = _fit(spec.reach[0], cx - x0 - SPOT_MARGIN, x1 - cx - SPOT_MARGIN)
        fy = _fit(spec.reach[1], cy - y0 - SPOT_MARGIN, y1 - cy - SPOT_MARGIN)
        return cx + spec.offset[0] * fx, cy + spec.offset[1] * fy


def _fit(reach: float, below: float, above: float) -> float:
    """The factor that keeps offsets up to ``reach`` within ``below`` and ``above`` of a centre."""
    if reach <= 0:
        return 1.0
    return max(0.0, min(1.0, below / reach, above / reach))


def _box(points: list[Point]) -> tuple[float, float, float, float]:
    xs, ys = [p[0] for p in points], [p[1] for p in points]
    return min(xs), min(ys), max(xs), max(ys)


def _overlap(a: tuple[float, float, float, float], b: tuple[float, float, float, float]) -> bool:
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def floors(site: Site) -> list[list[str]]:
    """Zones grouped into floors: zones sharing a room are on one floor (in file order)."""
    groups: list[list[str]] = []
    for zone in site.zones.values():
        joined = [g for g in groups if any(set(zone.rooms) & set(site.zones[z].rooms) for z in g)]
        merged = [z for g in joined for z in g] + [zone.id]
        groups = [g for g in groups if g not in joined] + [merged]
    return groups


def floor_offsets(site: Site, apart: bool = True) -> dict[str, Point]:
    """Per room, the shift that puts overlapping floors side by side (none unless ``apart``)."""
    if not apart:
        return dict.fromkeys(site.rooms, (0.0, 0.0))
    offsets: dict[str, Point] = {}
    placed: list[tuple[float, float, float, float]] = []
    for group in floors(site):
        rooms = list(dict.fromkeys(r for z in group for r in site.zones[z].rooms))
        box = _box([p for r in rooms for p in site.rooms[r].vertices])
        dx = 0.0
        if any(_overlap(box, other) for other in placed):
            dx = max(other[2] for other in placed) + FLOOR_GAP - box[0]
        placed.append((box[0] + dx, box[1], box[2] + dx, box[3]))
        offsets.update(dict.fromkeys(rooms, (dx, 0.0)))
    return offsets


def door_point(a: list[Point], b: list[Point]) -> Point:
    """The middle of the wall two rooms share (their touching bounding boxes), else halfway."""
    ba, bb = _box(a), _box(b)
    x0, y0, x1, y1 = max(ba[0], bb[0]), max(ba[1], bb[1]), min(ba[2], bb[2]), min(ba[3], bb[3])
    touching = x0 <= x1 + 1e-9 and y0 <= y1 + 1e-9 and (abs(x1 - x0) < 1e-9 or abs(y1 - y0) < 1e-9)
    if touching:
        return (x0 + x1) / 2, (y0 + y1) / 2
    return (ba[0] + ba[2] + bb[0] + bb[2]) / 4, (ba[1] + ba[3] + bb[1] + bb[3]) / 4


def _shift(points: list[Point], by: Point) -> list[Point]:
    return [(x + by[0], y + by[1]) for x, y in points]


def spot_offsets(n: int) -> list[Point]:
    """Offsets from a room's centre for ``n`` robots, centred: rows of up to ``SPOT_COLUMNS``,
    ``ROBOT_SPREAD`` apart, rows closer (a room's labels are above and below its middle)."""
    cols = min(n, SPOT_COLUMNS) or 1
    rows = math.ceil(n / cols) or 1
    return [(ROBOT_SPREAD * (i % cols - (cols - 1) / 2),
             -ROBOT_ROW_SPREAD * (i // cols - (rows - 1) / 2)) for i in range(n)]


def _robots(site: Site) -> dict[str, PlanRobot]:
    """Each robot with its spot among the robots of its floor (the ones it may share a room with)."""
    out = {}
    for group in floors(site):
        robots = [r for r in site.robots.values() if r.zone in group]
        offsets = spot_offsets(len(robots))
        reach = (max(abs(o[0]) for o in offsets), max(abs(o[1]) for o in offsets)) if offsets \
            else (0.0, 0.0)
        for r, offset in zip(robots, offsets, strict=True):
            out[r.id] = PlanRobot(id=r.id, zone=r.zone, start=r.start,
                                  gather=site.zones[r.zone].gather, offset=offset, reach=reach)
    return {r: out[r] for r in site.robots}


def floor_plan(site: Site, apart: bool = True) -> FloorPlan:
    """The site as one drawable plan; with ``apart`` false every room stays where the site puts
    it (the robots share one map, so one frame), floors that overlap included."""
    shift = floor_offsets(site, apart)
    gathers = {z.gather for z in site.zones.values()}
    rooms = {}
    for rid, room in site.rooms.items():
        outline = _shift(room.vertices, shift[rid])
        cx, cy = room.centre
        rooms[rid] = PlanRoom(id=rid, zones=site.zones_holding(rid), outline=outline,
                              centre=(cx + shift[rid][0], cy + shift[rid][1]), shift=shift[rid],
                              gather=rid in gathers,
                              words=list(room.words))
    doors = [PlanDoor(zone=z.id, a=a, b=b, at=door_point(rooms[a].outline, rooms[b].outline))
             for z in site.zones.values() for a, b in z.doors]
    return FloorPlan(name=site.name, rooms=rooms, doors=doors,
                     zones={z.id: list(z.rooms) for z in site.zones.values()},
                     robots=_robots(site),
                     bounds=_box([p for r in rooms.values() for p in r.outline]))
