"""The online learner: a particle filter with fixed-lag rejuvenation (SpCoSLAM 2.0 style)."""

from __future__ import annotations

import logging
from collections import deque
from collections.abc import Callable, Iterable, Sequence

import numpy as np

from onsite.errors import UsageError
from onsite.spatial_concepts.arrays import Array, Index
from onsite.spatial_concepts.config import SpatialConceptConfig
from onsite.spatial_concepts.estimates import Estimates, read_estimates
from onsite.spatial_concepts.history import AssignmentHistory
from onsite.spatial_concepts.informative import (
    local_words,
    weigh,
    weights_from_counts,
    word_regions,
)
from onsite.spatial_concepts.moves import improve
from onsite.spatial_concepts.observations import Observation
from onsite.spatial_concepts.posterior import Posterior, Sessions
from onsite.spatial_concepts.state import ParticleState
from onsite.spatial_concepts.tables import joint_factors
from onsite.spatial_concepts.vocabularies import Encoded, Vocabularies, feature_prior

log = logging.getLogger(__name__)

Progress = Callable[[int, int], None]


class SpatialConceptLearner:
    """Learns concepts and regions online from observations over fixed vocabularies."""

    def __init__(
        self,
        words: Sequence[str],
        objects: Sequence[str],
        *,
        config: SpatialConceptConfig | None = None,
        features: int = 0,
        origin: tuple[float, float] = (0.0, 0.0),
        seed: int = 0,
        feature_base: Sequence[float] | None = None,
    ) -> None:
        self.config = config or SpatialConceptConfig()
        self._vocabularies = Vocabularies(words, objects, features,
                                          np.asarray(origin, dtype=float), self.config)
        self.words, self.objects = self._vocabularies.words, self._vocabularies.objects
        self.feature_size, self.origin = features, self._vocabularies.origin
        self.seed = seed
        self._rng = np.random.default_rng(seed)
        self._state = ParticleState.empty(self.config.particles, *self._vocabularies.sizes)
        self._window: deque[tuple[Encoded, Index, Index]] = deque(maxlen=self.config.lag)
        self._history = AssignmentHistory()
        self._seen: list[Encoded] = []
        self._raw: list[Encoded] = []
        self.word_weights = np.ones(len(self.words))
        self.local_words = np.ones(len(self.words), dtype=bool)
        self._final: tuple[Index, Index] | None = None
        self._feature_prior = feature_prior(self.config, features, feature_base)
        self.steps = 0

    def fit(self, observations: Iterable[Observation], progress: Progress | None = None) -> None:
        """Learn from every observation in order; ``progress(done, total)`` after each."""
        items = list(observations)
        for n, obs in enumerate(items, 1):
            self.update(obs)
            if progress is not None:
                progress(n, len(items))

    def update(self, obs: Observation) -> None:
        """One time step: resample if degenerate, add the observation, rejuvenate the lag."""
        if self._final is not None:
            raise UsageError("the learner was refined; learn further with a new learner")
        enc = self.encode(obs)
        if self.config.sweeps:
            self._seen.append(enc)
        self._maybe_resample()
        c, k, mass, scale = self._assign(enc, float(self.steps))
        self._state.log_weights += np.log(mass) + scale
        self._state.add(c, k, enc)
        if len(self._window) == self._window.maxlen:
            _, old_c, old_k = self._window.popleft()
            self._history.finalise(old_c, old_k)
        self._window.append((enc, c, k))
        self.steps += 1
        self._rejuvenate()

    def estimates(self) -> Estimates:
        """The model's parameters read from the particle with the largest weight."""
        if self.steps == 0:
            raise UsageError("no observations learned yet; call update() or fit() first")
        best = int(np.argmax(self._state.log_weights))
        return read_estimates(self._state, best, self.steps, self.config, self.origin)

    def assignments(self) -> tuple[Index, Index]:
        """Every session's concept and region (dense labels of ``estimates()``), in order."""
        est = self.estimates()
        best = int(np.argmax(self._state.log_weights))
        c, k = self._final or self._history.labels(best, ((c, k) for _, c, k in self._window))
        return np.searchsorted(est.concept_slots, c), np.searchsorted(est.region_slots, k)

    def refine(self) -> None:
        """``config.sweeps`` Gibbs sweeps over every session for the best particle, then stop.

        Online learning cannot revisit sessions that left the lag window; a few sweeps over
        the whole log at the end can. With ``split_merge`` each sweep follows split and merge
        moves of whole concepts and regions (``moves``), and a last round of moves ends it.
        Afterwards the learner holds that one particle.
        """
        if not self.config.sweeps or self.steps == 0 or self._final is not None:
            return
        best = int(np.argmax(self._state.log_weights))
        c_all, k_all = self._history.labels(best, ((c, k) for _, c, k in self._window))
        self._state.select(np.array([best], dtype=np.intp))
        for _ in range(self.config.sweeps):
            self._reweigh(c_all, k_all)
            c_all, k_all = self._moves(c_all, k_all)
            self._sweep(c_all, k_all)
        self._reweigh(c_all, k_all)
        self._final = self._moves(c_all, k_all)
        self._reweigh(*self._final)  # names and weights from the regions kept, not those before

    def _reweigh(self, c_all: Index, k_all: Index) -> None:
        """``word_weights="informative"``: weigh every word by what it says of the regions.

        The weights follow the current regions (``informative.word_information``); the
        sessions' word counts are scaled by them and the particle is rebuilt on its labels.
        """
        if self.config.word_weights != "informative":
            return
        if not self._raw:
            self._raw = self._seen
        counts, said, sessions = word_regions(self._raw, k_all, len(self.words))
        self.word_weights = weights_from_counts(counts, sessions)
        self.local_words = local_words(said, sessions)
        self._seen = [weigh(e, self.word_weights) for e in self._raw]
        sizes = self._vocabularies.sizes
        self._state = ParticleState.from_labels(c_all, k_all, self._seen, sizes)

    def _sweep(self, c_all: Index, k_all: Index) -> None:
        """One Gibbs sweep over every session, in order, updating the labels in place."""
        total = float(self.steps - 1)
        for t, enc in enumerate(self._seen):
            self._state.add(c_all[t:t + 1], k_all[t:t + 1], enc, sign=-1.0)
            c, k, *_ = self._assign(enc, total)
            self._state.add(c, k, enc)
            c_all[t], k_all[t] = c[0], k[0]

    def _moves(self, c_all: Index, k_all: Index) -> tuple[Index, Index]:
        """Split and merge moves (``split_merge``); the particle is rebuilt on the new labels."""
        if not self.config.split_merge:
            return c_all, k_all
        sizes = self._vocabularies.sizes
        post = Posterior(Sessions.stack(self._seen, *sizes), self.config, self._feature_prior)
        c_all, k_all = improve(post, c_all, k_all, limit=len(self._seen))
        self._state = ParticleState.from_labels(c_all, k_all, self._seen, sizes)
        return c_all, k_all

    def encode(self, obs: Observation) -> Encoded:
        """Centre the position and turn the bags into (ids, counts) over the vocabularies."""
        return self._vocabularies.encode(obs)

    def _assign(self, enc: Encoded, total: float) -> tuple[Index, Index, Array, Array]:
        """Sample (C, i) for every particle from its table; also return the table's sum and
        scale: log(sum) + scale is the observation's log predictive (the weight update)."""
        self._state.ensure_free()
        factors = joint_factors(self._state, enc, total, self.config, self._feature_prior)
        c, k, mass = factors.sample(self._rng.random((factors.concept.shape[0],)))
        return c, k, mass, factors.scale

    def _rejuvenate(self) -> None:
        """Resample the assignments of the lag window, oldest first, excluding the newest."""
        total = float(self.steps - 1)
        for j in range(len(self._window) - 1):
            enc, c, k = self._window[j]
            self._state.add(c, k, enc, sign=-1.0)
            c, k, *_ = self._assign(enc, total)
            self._state.add(c, k, enc)
            self._window[j] = (enc, c, k)

    def _maybe_resample(self) -> None:
        """Systematic (or multinomial) resampling when the effective sample size is low."""
        lw = self._state.log_weights
        w = np.exp(lw - lw.max())
        w /= w.sum()
        r = w.size
        ess = 1.0 / float(np.sum(w * w))
        if self.config.resample == "systematic" and ess >= self.config.ess_threshold * r:
            return
        if self.config.resample == "systematic":
            points = (self._rng.random() + np.arange(r)) / r
        else:
            points = np.sort(self._rng.random(r))
        idx = np.minimum(np.searchsorted(np.cumsum(w), points), r - 1)
        self._state.select(idx)
        self._history.resampled(idx)
        self._window = deque(((e, c[idx], k[idx]) for e, c, k in self._window),
                             maxlen=self.config.lag)

