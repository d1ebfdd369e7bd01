"""A robot's belief about where one object is, updated by Bayes' rule as it searches.

The belief holds P(object at place) for the robot's places and the rest, P(object elsewhere),
for the places it cannot search. Not detecting the object at a place multiplies that place's
probability by the detector's miss rate before renormalising; a detection makes it certain.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from onsite.context import RobotView
from onsite.planning.allocate.cost import CostModel, distance, presence


@dataclass
class Belief:
    """P(place) for one object over one robot's places; ``elsewhere`` is the remaining mass."""

    places: dict[str, float]
    elsewhere: float
    visits: dict[str, int] = field(default_factory=dict)

    @classmethod
    def prior(cls, view: RobotView, obj: str, model: CostModel) -> Belief:
        """The robot's knowledge as a belief: P(in zone) spread by P(place | object)."""
        p_zone, p_place = presence(view, obj, model)
        rooms = list(dict.fromkeys([*view.places, *view.map.rooms]))
        floor = 1e-3 * p_zone  # places absent from the row keep a little mass: never unsearchable
        mass = {r: p_zone * p_place.get(r, 0.0) or floor for r in rooms}
        return cls(mass, max(1.0 - sum(mass.values()), 0.0))

    @classmethod
    def certain(cls, place: str, sure: float = 0.99) -> Belief:
        """The object was seen at ``place`` (by this robot or another)."""
        return cls({place: sure}, 1.0 - sure)

    def missed(self, place: str, miss_rate: float) -> None:
        """Bayes' rule after not detecting the object at ``place``."""
        self.visits[place] = self.visits.get(place, 0) + 1
        if place not in self.places:
            return
        self.places[place] *= miss_rate
        total = sum(self.places.values()) + self.elsewhere
        if total > 0:
            self.places = {p: v / total for p, v in self.places.items()}
            self.elsewhere /= total

    def found(self, place: str) -> None:
        self.places, self.elsewhere = {place: 1.0}, 0.0

    def next_place(self, view: RobotView, here: str, threshold: float, max_visits: int = 5,
                   likely_only: bool = True) -> str | None:
        """The most probable place worth a visit (ties: nearer): a likely one, or (with
        ``likely_only`` off) any place not yet searched or still above a fifth of the
        threshold; None when there is none."""
        best: tuple[float, float, str] | None = None
        for place, p in self.places.items():
            seen = self.visits.get(place, 0)
            likely = p >= threshold and seen < max_visits
            some = seen == 0 or (p >= threshold / 5 and seen < max_visits)
            if not (likely or (not likely_only and some)):
                continue
            d = distance(view, here, place)
            key = (-round(p, 3), d if math.isfinite(d) else 1e9, place)
            if best is None or key < best:
                best = key
        return best[2] if best else None

    def order(self) -> list[str]:
        """Places most probable first."""
        return sorted(self.places, key=lambda p: -self.places[p])
