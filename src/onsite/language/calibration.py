"""Calibration: each continuation's mean and spread of score over a set of prompts.

A baseline depends only on the model, the prompts and the continuation, never on the other
continuations scored beside it, so it is kept per continuation: in memory, in the response
cache (one entry per continuation) and in the tables shipped for the embedded model
(``baseline_tables``). A continuation already known costs nothing; a new one costs only its
own scoring. Scoring new continuations takes a while (every prompt is evaluated), so it logs
its progress (``onsite.language.calibration``, at INFO, on by default: the command line shows it
on stderr, on a terminal or not).
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable, Sequence
from typing import Protocol, TypeVar

from onsite.core.documents import JsonObject
from onsite.language.baseline_tables import (
    Spread,
    prompts_fingerprint,
    set_key,
    shipped,
    spread_from_entry,
    spread_of,
)
from onsite.language.checks import check_continuations, check_messages
from onsite.language.types import Message

log = logging.getLogger(__name__)
if log.level == logging.NOTSET:
    log.setLevel(logging.INFO)
PROGRESS_EVERY = 10.0
T = TypeVar("T")


class Calibrated(Protocol):
    """What a calibrator asks of its model (``onsite.language.base.ChatModel`` has it all)."""

    def cache_identity(self) -> str:
        """What tells the model apart in cache keys."""
        ...

    def score_fresh(self, prompt: list[Message], continuations: Sequence[str]) -> list[float]:
        """Scores asked of the backend, never of the response cache."""
        ...

    def cache_get(self, payload: JsonObject, decode: Callable[[JsonObject], T | None]
                  ) -> T | None:
        """The response cache's entry for ``payload``, decoded."""
        ...

    def cache_put(self, payload: JsonObject, entry: JsonObject) -> None:
        """Keep ``entry`` in the response cache under ``payload``."""
        ...


class Calibrator:
    """One model's calibration baselines: shipped tables, then memory, then the response cache."""

    def __init__(self, model: Calibrated) -> None:
        self.model = model
        self._known: dict[str, dict[str, Spread]] = {}

    def spreads(self, prompts: list[list[Message]], continuations: Sequence[str]) -> list[Spread]:
        """Each continuation's mean and spread of score over ``prompts``; only the continuations
        not known yet are scored, after every prompt."""
        prompts = [check_messages(p) for p in prompts]
        options = check_continuations(continuations)
        if not prompts:
            raise ValueError("a baseline needs at least one prompt")
        key, missing = self._missing(prompts, options)
        known = self._known[key]
        if missing:
            rows = self._score_all(prompts, missing)
            for j, option in enumerate(missing):
                known[option] = spread_of([row[j] for row in rows])
                self.model.cache_put(_entry(key, option), {"spread": list(known[option])})
        return [known[o] for o in options]

    def _score_all(self, prompts: list[list[Message]], missing: list[str]) -> list[list[float]]:
        """Every prompt's scores of the missing continuations, with progress in the log."""
        log.info("calibrating %d new continuation(s) over %d prompts (once; kept in the "
                 "response cache)", len(missing), len(prompts))
        started = last = time.monotonic()
        rows = []
        for done, prompt in enumerate(prompts, start=1):
            rows.append(self.model.score_fresh(prompt, missing))
            now = time.monotonic()
            if now - last >= PROGRESS_EVERY and done < len(prompts):
                last = now
                left = (now - started) / done * (len(prompts) - done)
                log.info("calibrating: %d of %d prompts, %.0f s, about %.0f s left", done,
                         len(prompts), now - started, left)
        log.info("calibrated %d continuation(s) in %.1f s", len(missing), time.monotonic() - started)
        return rows

    def unknown(self, prompts: list[list[Message]], continuations: Sequence[str]) -> list[str]:
        """The continuations whose baseline over ``prompts`` is not known yet (neither shipped,
        nor computed here, nor in the response cache): what ``spreads`` would score."""
        return self._missing([check_messages(p) for p in prompts],
                             check_continuations(continuations))[1]

    def key(self, prompts: list[list[Message]]) -> str:
        """The key of this model's baseline over ``prompts`` (recorded in its table)."""
        return set_key(self.model.cache_identity(), prompts)

    def _missing(self, prompts: list[list[Message]], options: list[str]) -> tuple[str, list[str]]:
        """The baseline's key, and the options not known for it yet."""
        identity = self.model.cache_identity()
        key = set_key(identity, prompts)
        if key not in self._known:
            self._known[key] = dict(shipped(identity, prompts_fingerprint(prompts), key))
        return key, [o for o in dict.fromkeys(options)
                     if o not in self._known[key] and not self._recall(key, o)]

    def _recall(self, key: str, option: str) -> bool:
        """Whether the response cache held ``option``'s baseline (now kept in memory)."""
        entry = self.model.cache_get(_entry(key, option), spread_from_entry)
        if entry is not None:
            self._known[key][option] = entry
        return entry is not None


def _entry(key: str, option: str) -> dict[str, str]:
    """What names one continuation's baseline in the response cache."""
    return {"spread": key, "continuation": option}
