"""Watching a fleet run: keep the site and knowledge the robots reported and, with a live server,
follow the run on it (the ``watch`` of ``onsite.fleet.coordinator.run_fleet``)."""

from __future__ import annotations

import logging
import threading
from collections.abc import Callable
from types import TracebackType

from onsite.execution.executor import Observer
from onsite.knowledge import KnowledgeSet
from onsite.pipeline import RunResult
from onsite.planning.planners import Planner
from onsite.planning.sequence import Sequencer
from onsite.planning.types import Allocation, Decomposition, DecompositionStatus, Subtask
from onsite.planning.view import PlanningContext, RobotView
from onsite.planning.wrapper import PlannerWrapper
from onsite.site import Site
from onsite.viz.follow import LiveRun
from onsite.viz.live import REFRESH, LiveServer, wait_for_client

log = logging.getLogger(__name__)

Plan = Callable[[str, str, Decomposition, Allocation], None]


class PlanTap(PlannerWrapper):
    """A planner that tells ``on_plan`` the instruction, its decomposition and first allocation."""

    def __init__(self, planner: Planner, on_plan: Plan):
        super().__init__(planner)
        self._on_plan = on_plan
        self._instruction = ""
        self._decomposition = Decomposition(subtasks=[], status=DecompositionStatus.OK)
        self._told = False

    def decompose(self, instruction: str, ctx: PlanningContext) -> Decomposition:
        self._instruction, self._decomposition = instruction, self.inner.decompose(instruction, ctx)
        return self._decomposition

    def allocate(self, subtasks: list[Subtask], ctx: PlanningContext) -> Allocation:
        allocation = self.inner.allocate(subtasks, ctx)
        self._tell(allocation)
        return allocation

    def sequencer(self, view: RobotView, ctx: PlanningContext) -> Sequencer:
        self._tell({})  # no allocation was asked for (nothing to do, or no robot can act)
        return self.inner.sequencer(view, ctx)

    def _tell(self, allocation: Allocation) -> None:
        if not self._told:
            self._told = True
            self._on_plan(self._instruction, self.name, self._decomposition, allocation)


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
    """Keeps what the robots reported; with a server, follows the run live (``LiveRun``)."""

    def __init__(self, server: LiveServer | None = None, *, obj: str | None = None, seed: int = 0,
                 client_timeout: float = 0.0):
        self.server, self.obj, self.seed, self.client_timeout = server, obj, seed, client_timeout
        self.site: Site | None = None
        self.knowledge: KnowledgeSet = {}
        self.live: LiveRun | None = None
        self._repeater: Repeater | None = None

    def planner(self, planner: Planner) -> Planner:
        """The planner to run with: tapped for its plan when the run is followed live."""
        return planner if self.server is None else PlanTap(planner, self._planned)

    def __call__(self, site: Site, knowledge: KnowledgeSet) -> Observer | None:
        self.site, self.knowledge = site, knowledge
        if self.server is None:
            return None
        self.live = LiveRun(self.server.channels, site, knowledge, obj=self.obj, seed=self.seed)
        if self.client_timeout > 0 and not wait_for_client(self.server, self.client_timeout):
            log.info("no Foxglove client within %.0f s; the robots start anyway", self.client_timeout)
        self._repeater = Repeater(self.live.refresh)
        return self.live

    def finish(self, result: RunResult) -> None:
        """The run ended: the live view gets what only the result says."""
        if self.live is not None:
            self.live.finish(result)

    def close(self) -> None:
        if self._repeater is not None:
            self._repeater.stop()
            self._repeater = None

    def __enter__(self) -> FleetWatch:
        return self

    def __exit__(self, kind: type[BaseException] | None, err: BaseException | None,
                 tb: TracebackType | None) -> None:
        self.close()

    def _planned(self, instruction: str, planner: str, decomposition: Decomposition,
                 allocation: Allocation) -> None:
        if self.live is None:
            return
        try:
            self.live.planned(instruction, planner, decomposition, allocation)
        except Exception as err:  # the live view must never stop the run
            log.warning("live view of the plan failed: %s", err)
