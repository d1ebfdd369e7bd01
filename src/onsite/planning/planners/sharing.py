"""Searchers of one zone share it: between places about as likely, one nobody has taken; and a
place a trip failed to reach is tried again before it counts as looked at."""

from __future__ import annotations

from collections import Counter

from onsite.context import RobotView
from onsite.planning.allocate.cost import distance
from onsite.planning.sequence.belief import Belief


def untaken(belief: Belief, view: RobotView, here: str, target: str, taken: set[str]) -> str:
    """``target``, or when another searcher has looked there or is heading there, the nearest
    place as likely (to the search's 3 decimals) that nobody has taken or visited yet."""
    if target not in taken:
        return target
    p = round(belief.places.get(target, 0.0), 3)
    free = [q for q, v in belief.places.items()
            if q not in taken and q != here and round(v, 3) == p and not belief.visits.get(q)]
    return min(free, key=lambda q: (distance(view, here, q), q)) if free else target


def gives_up(failed: Counter[str], place: str, tries: int) -> bool:
    """One more failed trip to ``place``: whether that was the last of ``tries``."""
    failed[place] += 1
    return failed[place] >= tries
