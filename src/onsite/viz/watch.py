"""Watching a fleet run: keep the site and knowledge the robots reported and, with a live server,
follow the run on it (the ``robots`` and ``plan`` hooks of a run, ``RunHooks``)."""

from __future__ import annotations

import logging
import threading
from collections.abc import Callable
from types import TracebackType

from onsite.execution.executor import Observer
from onsite.knowledge import KnowledgeSet
from onsite.occupancy import OccupancyMap
from onsite.runs import Plan, Robots, RunResult
from onsite.site import Site
from onsite.viz.follow import MOVE_EVERY, LiveRun
from onsite.viz.live import REFRESH, LiveServer, wait_for_client

log = logging.getLogger(__name__)


class Repeater:
    """Calls ``action`` every ``period`` seconds on a thread of its own until ``stop``."""

    def __init__(self, action: Callable[[], None], period: float = REFRESH):
        self._action, self._period = action, period
        self._stopped = threading.Event()
        self._thread = threading.Thread(target=self._loop, name="onsite-live-refresh", daemon=True)
        self._thread.start()

    def _loop(self) -> None:
        while not self._stopped.wait(self._period):
            try:
                self._action()
            except Exception as err:  # the live view must never stop the run
                log.warning("live refresh failed: %s", err)

    def stop(self) -> None:
        self._stopped.set()
        self._thread.join(timeout=5)


class FleetWatch:
    """Keeps what the robots reported; with a server, follows the run live (``LiveRun``), on the
    robots' map ``grid`` when there is one."""

    def __init__(self, server: LiveServer | None = None, *, obj: str | None = None, seed: int = 0,
                 client_timeout: float = 0.0, grid: OccupancyMap | None = None):
        self.server, self.obj, self.seed, self.client_timeout = server, obj, seed, client_timeout
        self.grid = grid
        self.site: Site | None = None
        self.knowledge: KnowledgeSet = {}
        self.live: LiveRun | None = None
        self.result: RunResult | None = None
        self._repeaters: list[Repeater] = []

    def __call__(self, robots: Robots) -> Observer | None:
        """The run's robots hook: keep the site and knowledge they reported; follow them live."""
        site, knowledge = robots.site, robots.knowledge
        self.site, self.knowledge = site, knowledge
        if self.server is None:
            return None
        self.live = LiveRun(self.server.channels, site, knowledge, obj=self.obj, seed=self.seed,
                            grid=self.grid)
        if self.client_timeout > 0 and not wait_for_client(self.server, self.client_timeout):
            log.info("no Foxglove client within %.0f s; the robots start anyway", self.client_timeout)
        self._repeaters = [Repeater(self.live.refresh), Repeater(self.live.move, MOVE_EVERY)]
        return self.live

    def finish(self, result: RunResult) -> None:
        """The run ended: the live view gets what only the result says."""
        self.result = result
        if self.live is not None:
            self.live.finish(result)

    def close(self) -> None:
        for repeater in self._repeaters:
            repeater.stop()
        self._repeaters = []

    def __enter__(self) -> FleetWatch:
        return self

    def __exit__(self, kind: type[BaseException] | None, err: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()

    def planned(self, plan: Plan) -> None:
        """The run's plan hook: the first plan goes to the live view (reallocations reach it as
        the observer's events)."""
        if self.live is None or plan.halted:
            return
        try:
            self.live.planned(plan.instruction, plan.planner, plan.decomposition, plan.allocation)
        except Exception as err:  # the live view must never stop the run
            log.warning("live view of the plan failed: %s", err)
