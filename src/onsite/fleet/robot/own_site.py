"""A robot's part of the site from its own knowledge, with no scenario: its taught places are its
rooms, its own area is its zone, the objects it knows are its labels.

A real robot knows its places by the words it was taught ("the office"), where they are (the
learned region's mean and spread, or a pose) and nothing of other robots' areas. Without a map
of doors between them, every two of its places are joined (travel is straight-line distance).
Where it delivers what it finds is the run's to say (``RunSpec.deliver_to``), unless the robot
is given one of its places for it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from itertools import combinations

from onsite.errors import UsageError
from onsite.knowledge import Place, RobotKnowledge
from onsite.limits import MAX_ID_CHARS, MAX_WORDS
from onsite.site import RobotSpec, Room, RoomPose, Site, Zone

MIN_HALF_WIDTH = 0.5
"""Half the side (m) of the square drawn for a place whose region is smaller or unknown."""
SPREAD = 2.0
"""A place's outline: its mean plus or minus this many standard deviations on each axis."""


@dataclass(frozen=True)
class SitePart:
    """What one robot tells of the site: the site's name, its zone, the zone's rooms, itself and
    the object labels (with aliases) its detector knows."""

    site: str
    zone: Zone
    rooms: list[Room]
    spec: RobotSpec
    labels: dict[str, list[str]]


def scenario_part(site: Site, robot: str, capacity: int | None = None) -> SitePart:
    """The robot's part of a given site (a scenario's), its capacity its backend's word."""
    zone, spec = site.zone_of(robot), site.robots[robot]
    if capacity is not None:
        spec = spec.model_copy(update={"capacity": capacity})
    return SitePart(site=site.name, zone=zone, rooms=[site.rooms[r] for r in zone.rooms], spec=spec,
                    labels={o: list(a) for o, a in site.labels.items()})


def own_part(robot: str, knowledge: RobotKnowledge, *, capacity: int | None = None,
             deliver_to: str | None = None) -> SitePart:
    """The robot's part of the site made from its knowledge alone: a room per taught place, its
    own zone (named after the robot) joining them all, and ``deliver_to`` (one of its places,
    or none: the run names it) as its delivery place."""
    if not knowledge.places:
        raise UsageError(f"robot {robot}: its knowledge has no places; teach it its places "
                         "first", param="knowledge")
    rooms = [_room(robot, p) for p in knowledge.places]
    ids = [r.id for r in rooms]
    if deliver_to is not None and deliver_to not in ids:
        raise UsageError(f"robot {robot}: the delivery place {deliver_to!r} is not one of its places "
                         f"({', '.join(ids)})", param="deliver_to")
    zone = Zone(id=robot, rooms=ids, doors=list(combinations(ids, 2)), gather=deliver_to or "")
    spec = RobotSpec(id=robot, zone=robot, start=deliver_to or ids[0], capacity=capacity or 1)
    return SitePart(site=f"{robot}'s own", zone=zone, rooms=rooms, spec=spec,
                    labels={o: [] for o in knowledge.objects})


def _room(robot: str, place: Place) -> Room:
    """A taught place as a room: its name, its other words, its outline and its pose."""
    name = place.name
    if len(name) > MAX_ID_CHARS:
        raise UsageError(f"robot {robot}: place name {name[:40]!r}... is longer than "
                         f"{MAX_ID_CHARS} characters", param="knowledge")
    pose = place.pose
    if pose is None:
        raise UsageError(f"robot {robot}: place {name!r} has no position; teach it there, give it "
                         "a pose, or serve the robot with the scenario that has its rooms",
                         param="knowledge")
    words = [w for w in sorted(place.words, key=lambda w: -place.words[w]) if w != name][:MAX_WORDS]
    return Room(id=name, rect=_outline(place, pose.x, pose.y), words=words,
                pose=RoomPose(x=pose.x, y=pose.y, yaw=math.remainder(pose.yaw, 2 * math.pi)))


def _outline(place: Place, x: float, y: float) -> tuple[float, float, float, float]:
    """The rectangle a place covers: its region's mean plus or minus ``SPREAD`` deviations
    (at least ``MIN_HALF_WIDTH``), else a small square at its pose."""
    cx, cy, hx, hy = x, y, MIN_HALF_WIDTH, MIN_HALF_WIDTH
    if place.mean is not None and place.covariance is not None:
        cx, cy = place.mean
        hx = max(MIN_HALF_WIDTH, SPREAD * math.sqrt(max(place.covariance[0][0], 0.0)))
        hy = max(MIN_HALF_WIDTH, SPREAD * math.sqrt(max(place.covariance[1][1], 0.0)))
    return cx - hx, cy - hy, cx + hx, cy + hy
