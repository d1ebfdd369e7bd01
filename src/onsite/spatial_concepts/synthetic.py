"""Teaching logs like real robots' (and their ground truth), for tests and benchmarks.

Real logs differ from the sessions generated from a scenario: a large floor with many small
places, several rooms that share one name, few sessions per place visited in no order,
filler words of a sentence, CNN place-class probabilities as image features (peaked,
place-dependent and noisy, similar for places that look alike) and coordinates in any unit.
``office_floor``, ``shared_names_home`` and ``building`` make such logs; ``teaching_home``
makes one like a person teaching a robot by voice (whole sentences whose fillers are said
everywhere, two names for each place, one name for two places); ``lab_floor`` one like a lab
taught by naming each place only, in Japanese spelled in hiragana (one word a session). Every
session's true place category (``place``) and place instance (``region``) come with them.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pydantic import BaseModel, Field

from onsite.knowledge import Name
from onsite.spatial_concepts.observations import MAX_SESSIONS, Observation

FILLERS = ["this", "is", "the", "here", "we", "are", "at", "called", "place"]
TEMPLATES = ["this is the {}", "here is the {}", "we are at the {}", "this place is called {}",
             "the name of this place is {}", "{} is here", "you are in the {} now", "{}"]
# (names, spots): two names for every place; the table is one name for two spots (metres)
TEACHING = [
    (("entrance", "hallway"), [(0.5, 0.5)]), (("kitchen", "galley"), [(8.5, 0.8)]),
    (("bookshelf", "shelves"), [(0.6, 4.0)]), (("sofa", "couch"), [(5.0, 6.8)]),
    (("television", "tv"), [(8.8, 6.5)]), (("bin", "trash"), [(4.5, 0.6)]),
    (("table", "table"), [(3.0, 3.0), (7.0, 3.5)]),
]


class SessionTruth(BaseModel):
    """The true place category and place instance of one session."""

    place: Name
    region: Name


class LogTruth(BaseModel):
    """Ground truth of a log: one entry per session, and each object's true place category."""

    sessions: list[SessionTruth] = Field(max_length=MAX_SESSIONS)
    objects: dict[Name, Name] = Field(default_factory=dict, max_length=10_000)


@dataclass(frozen=True)
class Spot:
    """One taught place instance: its category word, synonyms, box (metres) and objects."""

    category: str
    region: str
    box: tuple[float, float, float, float]
    synonyms: tuple[str, ...]
    objects: tuple[str, ...]


Log = tuple[list[Observation], LogTruth]


def office_floor(seed: int = 0, *, places: int = 16, sessions: int = 100, features: int = 0,
                 unit: float = 1.0) -> Log:
    """A 57 x 36 m office floor with ``places`` small places (2-4 m) taught in no order."""
    rng = np.random.default_rng([seed, 1])
    spots = _grid_spots(rng, places, (57.0, 36.0), (2.0, 4.0), [f"area{n}" for n in range(places)])
    return _log(spots, rng, sessions, features, unit)


def building(seed: int = 0, *, sessions: int = 70, features: int = 0, unit: float = 1.0) -> Log:
    """A 40 x 25 m building with 11 place categories, two of them in two rooms each."""
    rng = np.random.default_rng([seed, 2])
    names = ["lobby", "office", "lab", "kitchen", "meeting", "printer", "toilet", "stairs",
             "storage", "library", "lounge"]
    spots = _grid_spots(rng, 13, (40.0, 25.0), (3.0, 6.0), [*names, "office", "lab"])
    return _log(spots, rng, sessions, features, unit)


def shared_names_home(seed: int = 0, *, sessions: int = 80, features: int = 0,
                      unit: float = 1.0) -> Log:
    """A 14 x 10 m home where three bedrooms share the word ``bedroom``."""
    rng = np.random.default_rng([seed, 3])
    rooms = [("entrance", (0, 0, 3, 3)), ("kitchen", (3, 0, 8, 4)), ("living", (8, 0, 14, 5)),
             ("bathroom", (0, 3, 3, 6)), ("bedroom", (0, 6, 4, 10)), ("bedroom", (5, 6, 9, 10)),
             ("bedroom", (10, 6, 14, 10))]
    spots = [_spot(rng, name, f"{name}{n}", tuple(map(float, box)))  # type: ignore[arg-type]
             for n, (name, box) in enumerate(rooms)]
    return _log(spots, rng, sessions, features, unit)


def teaching_home(seed: int = 0, *, sessions: int = 90, features: int = 0,
                  unit: float = 1.0) -> Log:
    """A 10 x 8 m room taught by voice: sentences, two names a place, a table in two spots.

    Each session's ``utterance`` is a sentence from ``TEMPLATES`` around one of its place's
    names (as text, to be segmented), and no objects, like the SIGVerse teaching log of
    SpCoDataset.
    """
    rng = np.random.default_rng([seed, 4])
    spots = [Spot(names[0], f"{names[0]}{n}", (x - 0.6, y - 0.6, x + 0.6, y + 0.6), names, ())
             for names, centres in TEACHING for n, (x, y) in enumerate(centres)]
    obs, truth = _log(spots, rng, sessions, features, unit)
    said = [Observation(x=o.x, y=o.y, features=o.features, utterance=_sentence(rng, spot))
            for o, spot in zip(obs, _spots_of(truth, spots), strict=True)]
    return said, truth


LAB = ["きょういんべや", "かいぎしつ", "じむしつ", "しんしつ", "ろうか", "げんかん", "といれ",
       "きゅうとうしつ", "えれべーたー", "かいだん", "じっけんしつ", "しりょうしつ", "らうんじ",
       "こぴーしつ", "はかせのへや"]


def lab_floor(seed: int = 0, *, sessions: int = 90, features: int = 0, unit: float = 1.0) -> Log:
    """A 30 x 20 m lab floor with 15 places (2-5 m) named in hiragana, taught in no order, each
    session's words the place's name alone (``LAB``)."""
    rng = np.random.default_rng([seed, 5])
    spots = _grid_spots(rng, len(LAB), (30.0, 20.0), (2.0, 5.0), LAB)
    obs, truth = _log(spots, rng, sessions, features, unit)
    named = [o.model_copy(update={"words": [spot.category]})
             for o, spot in zip(obs, _spots_of(truth, spots), strict=True)]
    return named, truth


def _spots_of(truth: LogTruth, spots: list[Spot]) -> list[Spot]:
    """The spot of every session, from its true region."""
    by_region = {s.region: s for s in spots}
    return [by_region[t.region] for t in truth.sessions]


def _sentence(rng: np.random.Generator, spot: Spot) -> str:
    """One teaching sentence around one of the place's names."""
    name = str(rng.choice(spot.synonyms))
    return str(rng.choice(TEMPLATES)).format(name)


def _grid_spots(rng: np.random.Generator, count: int, size: tuple[float, float],
                side: tuple[float, float], names: list[str]) -> list[Spot]:
    """``count`` square places of random side, one per cell of a jittered grid."""
    cols = int(np.ceil(np.sqrt(count * size[0] / size[1])))
    rows = int(np.ceil(count / cols))
    cells = rng.permutation(rows * cols)[:count]
    out = []
    for n, cell in enumerate(cells):
        w, h = size[0] / cols, size[1] / rows
        s = float(rng.uniform(*side))
        x0 = (cell % cols) * w + float(rng.uniform(0, max(w - s, 0)))
        y0 = (cell // cols) * h + float(rng.uniform(0, max(h - s, 0)))
        out.append(_spot(rng, names[n], f"{names[n]}{n}", (x0, y0, x0 + s, y0 + s)))
    return out


def _spot(rng: np.random.Generator, name: str, region: str,
          box: tuple[float, float, float, float]) -> Spot:
    """A place with two synonyms of its name and two objects of its category."""
    return Spot(name, region, box, (f"{name}_a", f"{name}_b"), (f"{name}_obj1", f"{name}_obj2"))


def _log(spots: list[Spot], rng: np.random.Generator, sessions: int, features: int,
         unit: float) -> Log:
    """Sessions at random places (every place at least twice), in random order."""
    order = [*range(len(spots)), *range(len(spots))]
    order += [int(i) for i in rng.integers(0, len(spots), max(sessions - len(order), 0))]
    picks = rng.permutation(order)
    # features come from their own stream: with or without them, the sessions are the same
    (frng,) = rng.spawn(1)
    signatures = _signatures(frng, spots, features)
    objects = sorted({o for s in spots for o in s.objects})
    out, truth = [], []
    for i in picks:
        spot = spots[int(i)]
        x0, y0, x1, y1 = spot.box
        x, y = rng.uniform(x0, x1) * unit, rng.uniform(y0, y1) * unit
        seen = [o for o in objects if rng.random() < (0.7 if o in spot.objects else 0.02)]
        feats = _features(frng, signatures[spot.category]) if features else None
        out.append(Observation(x=round(float(x), 3), y=round(float(y), 3),
                               words=_words(rng, spot), objects=seen, features=feats))
        truth.append(SessionTruth(place=spot.category, region=spot.region))
    where = {o: s.category for s in spots for o in s.objects}
    return out, LogTruth(sessions=truth, objects=where)


def _words(rng: np.random.Generator, spot: Spot) -> list[str]:
    """A short teaching utterance: the place's name or a synonym, and filler words."""
    name = spot.category if rng.random() < 0.7 else str(rng.choice(spot.synonyms))
    fillers = [str(w) for w in rng.choice(FILLERS, size=int(rng.integers(0, 4)), replace=False)]
    return [*fillers, name] if rng.random() < 0.9 else fillers or [name]


def _signatures(rng: np.random.Generator, spots: list[Spot], size: int) -> dict[str, np.ndarray]:
    """Each category's mean scene-class logits: a few strong classes, shared in part."""
    if not size:
        return {}
    common = rng.normal(0.0, 1.0, size)
    out = {}
    for category in dict.fromkeys(s.category for s in spots):
        logits = common.copy()
        logits[rng.choice(size, 3, replace=False)] += rng.uniform(3.0, 5.0, 3)
        out[category] = logits
    return out


def _features(rng: np.random.Generator, logits: np.ndarray) -> list[float]:
    """A noisy softmax over scene classes (a CNN's place-class probabilities)."""
    z = logits + rng.normal(0.0, 1.0, logits.size)
    p = np.exp(z - z.max())
    return [round(float(v), 6) for v in p / p.sum()]
