"""Priors that adapt to a log: the region prior from the data's scale, the features' base.

With ``position_prior="adaptive"`` the region prior follows the log's own length scale, so a
log in centimetres or of a 50 m building needs no hand tuning:

- the place scale ``s`` is the lower quartile, over words heard in at least three sessions,
  of the RMS spread of those sessions' positions (a place's name is heard in that place; the
  quartile ignores filler words heard everywhere and names shared by several rooms, as long
  as they are fewer than three words in four); without such words, a quarter of the RMS
  spread of all positions;
- ``V0 = 1.5 s^2 I``: the paper's V0 = 2 I for rooms of about 4 m (s = 1.15 m);
- ``kappa0 = V0 / (2 S^2)`` with S^2 the positions' variance: a new region's prior predictive
  then spreads over the whole map instead of favouring the map's centre.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from onsite.spatial_concepts.config import SpatialConceptConfig
from onsite.spatial_concepts.observations import Observation

MIN_SESSIONS_PER_WORD = 3
LOCAL_SHARE = 0.5  # of the spread of all positions: a local word is heard in a part of the map


def adapt(config: SpatialConceptConfig, observations: Sequence[Observation]) -> SpatialConceptConfig:
    """The config with V0 and kappa0 derived from the data (``position_prior="adaptive"``)."""
    if config.position_prior != "adaptive":
        return config
    xy = np.array([(o.x, o.y) for o in observations], dtype=float)
    spread = float(np.mean(np.var(xy, axis=0)))
    if spread <= 0:
        return config
    s = place_scale(observations, xy) or 0.25 * np.sqrt(spread)
    v = round(1.5 * s * s, 6)
    kappa = min(config.kappa0, max(v / (2.0 * spread), 1e-6))
    return config.model_copy(update={"V0": ((v, 0.0), (0.0, v)), "kappa0": round(kappa, 8)})


def place_scale(observations: Sequence[Observation], xy: np.ndarray) -> float | None:
    """Median RMS spread of the positions of the sessions that heard each local word.

    A word heard in at least three sessions is local when its spread is under half the
    spread of all positions: a place's name is heard in that place, filler words and names of
    rooms all over the map are not. Without local words: the lower quartile of every word's.
    """
    rows: dict[str, list[int]] = {}
    for n, o in enumerate(observations):
        for w in set(o.words):
            rows.setdefault(w, []).append(n)
    spreads = [float(np.sqrt(np.mean(np.var(xy[r], axis=0))))
               for r in rows.values() if len(r) >= MIN_SESSIONS_PER_WORD]
    spreads = [v for v in spreads if v > 0]
    local = [v for v in spreads if v < LOCAL_SHARE * np.sqrt(np.mean(np.var(xy, axis=0)))]
    if local:
        return float(np.median(local))
    return float(np.quantile(spreads, 0.25)) if spreads else None


def feature_base(observations: Sequence[Observation]) -> list[float] | None:
    """The log's mean feature histogram (each session's histogram normalised first)."""
    if not observations or observations[0].features is None:
        return None
    f = np.array([o.features or [] for o in observations], dtype=float)
    totals = f.sum(axis=1, keepdims=True)
    share = np.divide(f, totals, out=np.zeros_like(f), where=totals > 0)
    mean = share.mean(axis=0)
    return [float(v) for v in mean] if mean.sum() > 0 else None
