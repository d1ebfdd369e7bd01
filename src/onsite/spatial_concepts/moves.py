"""Split and merge moves over the whole log, kept when they raise the collapsed posterior.

A Gibbs step moves one session at a time. A session that leaves a region spanning two rooms
must open a new region alone, under the prior predictive that spreads over the whole map; a
session that leaves a concept holding two places must open a new concept with nothing of the
words, objects and features its place shares with the sessions it leaves behind. Both lose
to staying put, so such merges are local modes that more sweeps do not leave. These moves
change groups of sessions at once and are scored on the same model (``posterior``):

- merge two concepts, or two regions;
- split a concept by region (the sessions of one of its regions become a new concept);
- split a region by concept (one concept's sessions in it become a new region);
- split a region in two by position (2-means), with or without a new concept for one half;
- split a concept by a word (its sessions that heard it), into a new concept or into another
  concept that heard the word, in a new region.

In each round every move that raises the log posterior is applied, best first, unless it
touches a concept or region an applied move of the round touched (the posterior is a sum of
per-concept and per-region terms, so the gains of the rest still hold); rounds repeat until no
move raises it: a greedy search for the posterior's mode, which the knowledge is read from.
"""

from __future__ import annotations

from collections.abc import Iterator
from itertools import count

import numpy as np

from onsite.spatial_concepts.arrays import Array, Index
from onsite.spatial_concepts.posterior import Posterior, groups

Move = tuple[Index, Index, Index]  # sessions, their new concepts, their new regions
MIN_GAIN = 1e-6
MIN_SPLIT = 4  # sessions a region needs before it is split by position
EMPTY = np.zeros(0, dtype=np.intp)


def improve(post: Posterior, concepts: Index, regions: Index, limit: int) -> tuple[Index, Index]:
    """Rounds of moves while one raises the posterior (at most ``limit``); dense labels."""
    search = Search(post, concepts, regions)
    for _ in range(limit):
        if not search.step():
            break
    return _dense(search.c), _dense(search.k)


class Search:
    """The current labels and the posterior terms of every concept and region."""

    def __init__(self, post: Posterior, concepts: Index, regions: Index) -> None:
        self.post = post
        self.c, self.k = concepts.copy(), regions.copy()
        self._stamps = count()
        self._versions: dict[tuple[str, int], tuple[bytes, int]] = {}
        self._gains: dict[tuple[object, ...], float] = {}  # this round's moves
        self._last_gains = self._gains  # the last round's
        self._new = (-1, -1)  # this round's new concept and region labels
        self._terms()

    def _terms(self) -> None:
        """The members of every concept, region and (concept, region) pair in use (sorted
        session indices), each concept's and region's term of the posterior, and a version of
        each that changes when its members (or their regions, for a concept) do."""
        self._concepts = groups(self.c)
        self._regions = groups(self.k)
        post = self.post
        self._concept_terms = {a: post.concept(m, self.k[m]) for a, m in self._concepts.items()}
        self._region_terms = {r: post.region(m) for r, m in self._regions.items()}
        width = int(self.k.max()) + 1
        self._pairs = {divmod(key, width): m for key, m in groups(self.c * width + self.k).items()}
        seen = {("c", a): m.tobytes() + self.k[m].tobytes() for a, m in self._concepts.items()}
        seen |= {("k", r): m.tobytes() for r, m in self._regions.items()}
        self._versions = {label: (content, self._version(label, content))
                          for label, content in seen.items()}

    def _version(self, label: tuple[str, int], content: bytes) -> int:
        """The label's version: kept while its content is the same, else a new one."""
        known = self._versions.get(label)
        return known[1] if known is not None and known[0] == content else next(self._stamps)

    def step(self) -> bool:
        """Apply the moves that raise the posterior, best first, each on labels no other
        applied move touched (so its gain still holds); False when none raises it."""
        new_c, new_k = self._new = int(self.c.max()) + 1, int(self.k.max()) + 1
        self._last_gains, self._gains = self._gains, {}
        scored = [(g, n, m) for n, m in enumerate(self.moves()) if (g := self.gain(m)) > MIN_GAIN]
        scored.sort(key=lambda item: (-item[0], item[1]))
        touched_c, touched_k = {new_c}, {new_k}
        for _, _, (idx, c_to, k_to) in scored:
            cs, ks = {*self.c[idx].tolist(), *c_to.tolist()}, {*self.k[idx].tolist(), *k_to.tolist()}
            if (cs - {new_c}) & touched_c or (ks - {new_k}) & touched_k:
                continue
            touched_c |= cs
            touched_k |= ks
            # each move's new concept or region gets a label of its own
            self.c[idx] = np.where(c_to == new_c, int(self.c.max()) + 1, c_to)
            self.k[idx] = np.where(k_to == new_k, int(self.k.max()) + 1, k_to)
        self._terms()
        return bool(scored)

    def gain(self, move: Move) -> float:
        """Change of the log posterior if ``move`` were applied (the last round's value when
        the move and the concepts and regions it touches are as they were then)."""
        idx, c_new, k_new = move
        c_old, k_old = self.c[idx], self.k[idx]
        cs, ks = {*c_old.tolist(), *c_new.tolist()}, {*k_old.tolist(), *k_new.tolist()}
        new_c, new_k = self._new  # the new labels as -1: their values change between rounds
        key = (idx.tobytes(), np.where(c_new == new_c, -1, c_new).tobytes(),
               np.where(k_new == new_k, -1, k_new).tobytes(),
               tuple((-1, -1) if a == new_c else (a, self._stamp("c", a)) for a in cs),
               tuple((-1, -1) if r == new_k else (r, self._stamp("k", r)) for r in ks))
        out = self._last_gains.get(key)
        if out is None:
            out = self._gain(move, c_old, k_old, cs, ks)
        self._gains[key] = out
        return out

    def _stamp(self, kind: str, label: int) -> int:
        known = self._versions.get((kind, label))
        return -1 if known is None else known[1]

    def _gain(self, move: Move, c_old: Index, k_old: Index, cs: set[int], ks: set[int]) -> float:
        """``gain`` computed: a move that keeps every session's concept (or region) keeps
        every concept's (region's) members, whose terms are taken as they are."""
        idx, c_new, k_new = move
        post, out = self.post, 0.0
        same_c, same_k = np.array_equal(c_old, c_new), np.array_equal(k_old, k_new)
        moving = np.zeros(self.c.size, dtype=bool)
        moving[idx] = True
        for a in cs:
            old = self._concepts.get(a, EMPTY)
            if old.size:
                out -= self._concept_terms[a]
            joining = idx if same_c else idx[c_new == a]
            new = old if same_c else _moved(old, moving, joining)
            if new.size:  # without sessions joining, none of the moved ones is among them
                out += post.concept(new, self.k[new] if same_k or not joining.size
                                    else _relabel(self.k, new, idx, k_new))
        for r in ks:
            old = self._regions.get(r, EMPTY)
            if old.size:
                out -= self._region_terms[r]
            if same_k:
                out += self._region_terms[r]
                continue
            new = _moved(old, moving, idx[k_new == r])
            if new.size:
                out += post.region(new)
        return out

    def moves(self) -> Iterator[Move]:
        """Every candidate merge and split of the current labels."""
        c, k = self.c, self.k
        new_c, new_k = int(c.max()) + 1, int(k.max()) + 1
        concepts, regions = list(self._concepts), list(self._regions)  # in label order
        for i, a in enumerate(concepts):
            for b in concepts[i + 1:]:
                idx = self._concepts[b]
                yield idx, np.full(idx.size, a), k[idx]
        for i, r in enumerate(regions):
            for s in regions[i + 1:]:
                idx = self._regions[s]
                yield idx, c[idx], np.full(idx.size, r)
        for a, r in self._pair_order():
            idx = self._pairs[a, r]
            if idx.size < self._concepts[a].size:
                yield idx, np.full(idx.size, new_c), k[idx]
            if idx.size < self._regions[r].size:
                yield idx, c[idx], np.full(idx.size, new_k)
        for r in regions:
            half = self._half(self._regions[r])
            if half is not None:
                yield half, c[half], np.full(half.size, new_k)
                yield half, np.full(half.size, new_c), np.full(half.size, new_k)
        yield from self._word_moves(new_c, new_k)

    def _pair_order(self) -> set[tuple[int, int]]:
        """The (concept, region) pairs in use, as a set built in the sessions' order (the order
        the moves are tried in, which breaks ties between equal gains)."""
        first = sorted((int(m[0]), pair) for pair, m in self._pairs.items())
        return {pair for _, pair in first}

    def _word_moves(self, new_c: int, new_k: int) -> Iterator[Move]:
        """Split a concept by a word: the sessions that heard it become a new concept in a
        new region, or join another concept that heard it, in a new region.

        Two places merged into one region and concept differ in their names only, and one
        name said in two places belongs to one concept with two regions: both are moves of
        the sessions that heard one word. (A new concept in the same region is no move: two
        names said in one spot are one place with two words, which such a split would part.)"""
        heard: dict[int, set[int]] = {}
        for a, members in self._concepts.items():
            row, ids, values = self.post.s.words.entries(members)
            heard[a] = {int(w) for w in np.unique(ids[values > 0])}
            for w in heard[a]:
                idx = members[np.unique(row[ids == w])]
                if idx.size == members.size:
                    continue
                yield idx, np.full(idx.size, new_c), np.full(idx.size, new_k)
        for a, members in self._concepts.items():
            row, ids, _ = self.post.s.words.entries(members)
            for w in heard[a]:
                idx = members[np.unique(row[ids == w])]
                for b in heard:
                    if b != a and w in heard[b]:
                        yield idx, np.full(idx.size, b), np.full(idx.size, new_k)

    def _half(self, members: Index) -> Index | None:
        """One side of a 2-means split of the members' positions (None if too few)."""
        if members.size < MIN_SPLIT:
            return None
        side = two_means(self.post.s.x[members])
        return members[side] if 0 < side.sum() < side.size else None


def _moved(members: Index, moving: np.ndarray, joining: Index) -> Index:
    """The group's members after the move: those not moving, plus the sessions joining it."""
    if not joining.size:
        staying: Index = members[~moving[members]]
        return staying
    if not members.size:
        return joining
    out: Index = np.sort(np.concatenate([members[~moving[members]], joining]))
    return out


def _relabel(labels: Index, members: Index, idx: Index, new: Index) -> Index:
    """``labels[members]`` with the moved sessions (sorted ``idx``) given their ``new`` labels."""
    out = labels[members].copy()
    pos = np.minimum(np.searchsorted(idx, members), idx.size - 1)
    hit = idx[pos] == members
    out[hit] = new[pos[hit]]
    return out


def two_means(x: Array, rounds: int = 10) -> np.ndarray:
    """Lloyd's 2-means from a cut through the mean across the principal axis."""
    centred = x - x.mean(axis=0)
    _, _, vt = np.linalg.svd(centred, full_matrices=False)
    side = centred @ vt[0] > 0
    for _ in range(rounds):
        if side.all() or not side.any():
            break
        a, b = x[side].mean(axis=0), x[~side].mean(axis=0)
        nxt = ((x - a) ** 2).sum(axis=1) < ((x - b) ** 2).sum(axis=1)
        if np.array_equal(nxt, side):
            break
        side = nxt
    out: np.ndarray = side
    return out


def _dense(labels: Index) -> Index:
    """Labels renumbered 0.. in order of first use."""
    _, first, inverse = np.unique(labels, return_index=True, return_inverse=True)
    rank = np.argsort(np.argsort(first))
    out: Index = rank[inverse].astype(np.intp)
    return out
