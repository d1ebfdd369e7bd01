"""A robot's map of its zone: rooms, their centres and poses, and the doors between them.

A real robot has this from SLAM. It holds no object locations, so planners may use it for
travel distances and the simulator uses it for travel times.
"""

from __future__ import annotations

import math

import numpy as np
from scipy.sparse.csgraph import csgraph_from_dense, shortest_path

from onsite.core.skills import Pose
from onsite.site import Site


class ZoneMap:
    """Door-graph distances between the rooms of one zone (centre to centre, in metres)."""

    def __init__(self, centres: dict[str, tuple[float, float]], doors: list[tuple[str, str]],
                 poses: dict[str, Pose] | None = None):
        self.rooms = list(centres)
        self.centres = centres
        self.poses = poses if poses is not None else {
            r: Pose(x=x, y=y) for r, (x, y) in centres.items()}
        self._index = {r: i for i, r in enumerate(self.rooms)}
        graph = np.full((len(self.rooms), len(self.rooms)), np.inf)
        for a, b in doors:
            d = math.dist(centres[a], centres[b])
            graph[self._index[a], self._index[b]] = graph[self._index[b], self._index[a]] = d
        # inf marks "no door", so a door between rooms whose centres coincide (0 m) stays an edge
        self._dist = shortest_path(csgraph_from_dense(graph, null_value=np.inf), directed=False)

    @classmethod
    def for_robot(cls, site: Site, robot: str) -> ZoneMap:
        """The map of the zone ``robot`` is confined to."""
        zone = site.zone_of(robot)
        centres = {r: site.rooms[r].centre for r in zone.rooms}
        return cls(centres, zone.doors, {r: site.rooms[r].navigation_pose for r in zone.rooms})

    def pose(self, room: str) -> Pose | None:
        """Where a robot drives to reach ``room`` (the room's pose, else its centre)."""
        return self.poses.get(room)

    def has(self, room: str) -> bool:
        return room in self._index

    def distance(self, a: str, b: str) -> float:
        """Shortest door-graph distance; ``inf`` if either room is unknown or unreachable."""
        if a not in self._index or b not in self._index:
            return math.inf
        return float(self._dist[self._index[a], self._index[b]])
