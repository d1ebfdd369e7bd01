"""Turning the best particle's estimates into a robot's on-site knowledge.

Regions with tiny mass P(i) are dropped; each remaining region is named by its most
likely place-name word (so ``here`` or ``room`` never names a place). Regions that get the
same name are merged into one place (or, with ``merge_duplicate_names=False``, renamed
``name_2``, ...). Places are ordered like the place-name words. A place's navigation target
(``pose``) is the mean of its heaviest region, in metres; a name merged over two spots keeps
every spot's mean in ``poses``, heaviest first (the moment-matched mean may lie between them).
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from onsite.core.documents import JsonObject
from onsite.core.skills import Pose
from onsite.errors import UsageError
from onsite.knowledge import ObjectPresence, Place, RobotKnowledge
from onsite.spatial_concepts.arrays import Array, Index
from onsite.spatial_concepts.config import SpatialConceptConfig
from onsite.spatial_concepts.estimates import Estimates


def to_knowledge(
    robot: str,
    est: Estimates,
    *,
    words: Sequence[str],
    objects: Sequence[str],
    place_words: Sequence[str],
    config: SpatialConceptConfig,
    source: JsonObject,
    listed: Sequence[str] | None = None,
    unit: float = 1.0,
) -> RobotKnowledge:
    """The RobotKnowledge of one robot: named places, their words, P(i | o) and marginals.

    ``listed``: the words a place may list among its top words (default: every word); with
    them a place lists only words it makes likelier than they are overall, P(w | place) >
    P(w): its own names, not the names of other places its prior gives a little mass.
    ``unit``: map units of the positions per metre (100: centimetres); a place's poses are
    its regions' means in metres.
    """
    keep, groups = layout(est, words=words, place_words=place_words, config=config,
                          listed=listed)
    p_wi = est.words_given_region()
    allowed = set(words if listed is None else listed)
    rows = np.array([i for i, w in enumerate(words) if w in allowed], dtype=np.intp)
    overall = _overall(p_wi, est.region_mass()) if listed is not None else None
    places = [
        _place(f"place{n}", name, keep[members], est, p_wi, list(words), config.top_words,
               rows, overall, unit)
        for n, (name, members) in enumerate(groups, 1)
    ]
    p_io = est.regions_given_object()[:, keep]
    marginal = est.object_marginal()
    table = {
        obj: ObjectPresence(
            marginal=round(float(marginal[d]), 6),
            presence={name: round(float(p_io[d, members].sum()), 6) for name, members in groups},
        )
        for d, obj in enumerate(objects)
    }
    return RobotKnowledge(robot=robot, places=places, objects=table, source=source)


def layout(
    est: Estimates, *, words: Sequence[str], place_words: Sequence[str],
    config: SpatialConceptConfig, listed: Sequence[str] | None = None,
) -> tuple[Index, list[tuple[str, list[int]]]]:
    """The regions kept (mass >= min_region_mass) and the places: (name, positions in keep).

    With ``listed`` (the words taken as place names), a region that makes none of the
    place-name words likelier than it is overall is named by its likeliest listed word.
    """
    mass = est.region_mass()
    keep = np.flatnonzero(mass >= config.min_region_mass)
    if keep.size == 0:
        keep = np.array([int(np.argmax(mass))])
    p_wi = est.words_given_region()
    names = _names(p_wi[:, keep], list(words), place_words)
    order = list(place_words)
    if listed:
        names = _own_names(names, p_wi, keep, _overall(p_wi, mass), list(words), listed)
        order = list(dict.fromkeys([*place_words, *listed]))
    return keep, _group(names, mass[keep], order, config.merge_duplicate_names)


def _overall(p_wi: Array, mass: Array) -> Array:
    """P(w) over every region: sum_i P(w | i) P(i)."""
    out: Array = (p_wi @ mass) / mass.sum()
    return out


def _own_names(names: list[str], p_wi: Array, keep: Index, overall: Array, words: list[str],
               listed: Sequence[str]) -> list[str]:
    """Each region's name, or its likeliest listed word where the name says nothing of it."""
    rows = [words.index(w) for w in listed if w in words]
    out = []
    for name, i in zip(names, keep, strict=True):
        w = words.index(name)
        out.append(name if p_wi[w, i] > overall[w] else words[rows[int(np.argmax(p_wi[rows, i]))]])
    return out


def region_places(keep: Index, groups: list[tuple[str, list[int]]], regions: int) -> list[str | None]:
    """The place each region belongs to (None for a dropped region)."""
    out: list[str | None] = [None] * regions
    for name, members in groups:
        for m in members:
            out[int(keep[m])] = name
    return out


def _names(p_wi: Array, words: list[str], place_words: Sequence[str]) -> list[str]:
    """Each region's most likely place-name word."""
    candidates = [w for w in place_words if w in words]
    if not candidates:
        raise UsageError(
            f"none of the place-name words ({', '.join(place_words) or 'none given'}) was "
            f"heard in the observations; give words that occur in them"
        )
    rows = [words.index(w) for w in candidates]
    return [candidates[int(i)] for i in np.argmax(p_wi[rows], axis=0)]


def _group(
    names: list[str], mass: Array, place_words: Sequence[str], merge: bool
) -> list[tuple[str, list[int]]]:
    """(place name, member region positions), ordered like the place words, heaviest first."""
    order = sorted(range(len(names)), key=lambda i: (list(place_words).index(names[i]), -mass[i]))
    groups: dict[str, list[int]] = {}
    for i in order:
        name = names[i]
        if not merge:
            taken = sum(1 for g in groups if g == name or g.startswith(f"{name}_"))
            name = name if taken == 0 else f"{name}_{taken + 1}"
        groups.setdefault(name, []).append(i)
    return list(groups.items())


def spots(est: Estimates, members: Index, unit: float = 1.0) -> list[Pose]:
    """The means of a place's regions (heaviest first) as poses in metres on the map."""
    return [Pose(x=round(float(est.mean[k, 0]) / unit, 4), y=round(float(est.mean[k, 1]) / unit, 4))
            for k in members]


def _place(
    pid: str, name: str, members: Index, est: Estimates, p_wi: Array, words: list[str], top: int,
    rows: Index, overall: Array | None, unit: float,
) -> Place:
    """One place: top words (of ``rows``, above ``overall`` if given) by P(w | place), the
    moment-matched Gaussian, and its regions' means as poses (``spots``)."""
    weight = est.region_mass()[members]
    weight = weight / weight.sum()
    p_w = p_wi[:, members] @ weight
    if overall is not None:  # the place's own words, else its name
        own = rows[p_w[rows] > overall[rows]]
        rows = own if own.size else np.array([words.index(name)], dtype=np.intp)
    best = rows[np.argsort(-p_w[rows], kind="stable")[:top]]
    poses = spots(est, members, unit)
    mean = weight @ est.mean[members]
    spread = est.mean[members] - mean
    cov = np.einsum("k,kij->ij", weight, est.covariance[members])
    cov = cov + np.einsum("k,ki,kj->ij", weight, spread, spread)
    return Place(
        id=pid, name=name, words={words[int(i)]: round(float(p_w[i]), 6) for i in best},
        mean=[round(float(v), 4) for v in mean],
        covariance=[[round(float(v), 5) for v in row] for row in cov],
        pose=poses[0], poses=poses,
    )
