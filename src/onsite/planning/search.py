"""The order in which a robot searches its places for an object: shared by the sequencers,
which search in it, and the cost model, which prices the search."""

from __future__ import annotations

import math

from onsite.context import RobotView


def search_order(view: RobotView, obj: str, here: str) -> list[str]:
    """The robot's places for ``obj``: most likely first, ties (to 3 decimals) by distance.

    Places the robot has no probability for (an unseen object, or a place absent from its
    row) come after the known ones, nearest first; then the rooms of its map that never
    became a learned place (weak knowledge must not leave rooms unsearched).
    """
    presence = dict(view.knowledge.ranked_places(obj))
    learned = set(view.places)

    def key(place: str) -> tuple[float, int, float]:
        d = view.map.distance(here, place)
        return (-round(presence.get(place, -1.0), 3), int(place not in learned),
                d if math.isfinite(d) else 1e9)

    return sorted(dict.fromkeys([*view.places, *view.map.rooms]), key=key)
