"""Rooms as poses on the map: a room's centroid (where a robot is sent to reach it), and the
room a pose lies in (where a driven-to goal ends)."""

from __future__ import annotations

import math

from onsite.core.skills import Pose
from onsite.site import Room, Site


def room_pose(room: Room) -> Pose:
    """The pose that stands for a room: the scenario's ``pose`` for it, else its centre."""
    return room.navigation_pose


def room_at(site: Site, rooms: list[str], x: float, y: float) -> str | None:
    """The first room of ``rooms`` holding (x, y); else the one whose centroid is nearest within
    0.5 m (so list the robot's own floor first: floors share coordinates)."""
    for rid in rooms:
        if site.rooms[rid].contains(x, y):
            return rid
    near = min(rooms, key=lambda r: math.dist(site.rooms[r].centre, (x, y)), default=None)
    if near is not None and math.dist(site.rooms[near].centre, (x, y)) <= 0.5:
        return near
    return None


def place_poses(site: Site, robot: str) -> dict[str, Pose]:
    """A pose for every place name of a robot's zone: each room id, and each word naming one
    room of the zone only (an ambiguous word has no pose)."""
    rooms = site.rooms_of(robot)
    poses = {r.id: room_pose(r) for r in rooms}
    words: dict[str, list[Room]] = {}
    for room in rooms:
        for word in room.words:
            words.setdefault(word, []).append(room)
    for word, holders in words.items():
        if len(holders) == 1 and word not in poses:
            poses[word] = room_pose(holders[0])
    return poses
