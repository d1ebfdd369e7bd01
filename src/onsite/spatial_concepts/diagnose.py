"""What a learned knowledge file is unsure of, so that a person can fix a teaching session.

Read from the knowledge alone (no log, no truth): a word that names two places (a name
shared, or one place split in two), two places whose poses almost coincide (one place split),
and a place whose regions lie far apart (two places merged). A place's several words are its
synonyms, not a doubt. The place most often in doubt is the one to teach again next.
"""

from __future__ import annotations

import math
from collections import Counter
from dataclasses import dataclass
from itertools import combinations
from typing import Literal

from onsite.knowledge import RobotKnowledge

Kind = Literal["shared name", "close places", "spread place"]


@dataclass(frozen=True)
class Thresholds:
    """When a doubt is said: a word at this probability in two places, poses nearer than
    ``near`` metres, a place's regions farther apart than ``spread`` metres."""

    shared: float = 0.2
    near: float = 1.0
    spread: float = 4.0


@dataclass(frozen=True)
class Finding:
    """One doubt about a robot's knowledge: its kind, the places, and what to do, in a line."""

    robot: str
    kind: Kind
    places: tuple[str, ...]
    detail: str


def diagnose(k: RobotKnowledge, limits: Thresholds | None = None) -> list[Finding]:
    """Every doubt about ``k``'s places, shared names first."""
    t = limits or Thresholds()
    return [*_shared(k, t), *_close(k, t), *_spread(k, t)]


def teach_next(findings: list[Finding]) -> str | None:
    """The place most often in doubt (the first such, on a tie); None when nothing is."""
    counts = Counter(p for f in findings for p in f.places)
    return counts.most_common(1)[0][0] if counts else None


def _shared(k: RobotKnowledge, t: Thresholds) -> list[Finding]:
    out = []
    words = sorted({w for p in k.places for w in p.words})
    for word in words:
        holders = [(p.name, p.words[word]) for p in k.places if p.words.get(word, 0.0) >= t.shared]
        if len(holders) > 1:
            said = " and ".join(f"{name} ({prob:.2f})" for name, prob in holders)
            out.append(Finding(k.robot, "shared name", tuple(n for n, _ in holders),
                               f"{word!r} names {said}: one place taught as two, or two places "
                               "one name; teach them apart or give one another name"))
    return out


def _close(k: RobotKnowledge, t: Thresholds) -> list[Finding]:
    out = []
    for a, b in combinations([p for p in k.places if p.pose is not None], 2):
        assert a.pose is not None and b.pose is not None
        apart = math.dist((a.pose.x, a.pose.y), (b.pose.x, b.pose.y))
        if apart < t.near:
            out.append(Finding(k.robot, "close places", (a.name, b.name),
                               f"{a.name} and {b.name} are {apart:.1f} m apart: maybe one place "
                               "taught as two"))
    return out


def _spread(k: RobotKnowledge, t: Thresholds) -> list[Finding]:
    out = []
    for p in k.places:
        far = max((math.dist((a.x, a.y), (b.x, b.y)) for a, b in combinations(p.poses, 2)),
                  default=0.0)
        if far > t.spread:
            out.append(Finding(k.robot, "spread place", (p.name,),
                               f"{p.name} holds {len(p.poses)} regions up to {far:.1f} m apart: "
                               "maybe two places under one name"))
    return out
