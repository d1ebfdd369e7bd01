"""What the outside hears of a run, and how it stops it: one set of hooks for every provider.

Stages (for a progress line), plans (the first and each reallocated one: a journal, a live
view), the robots as the provider yields them (a live view's site), each step's start and end
(an observer), and a ``Stop`` to end the run early. A failing hook is logged, never raised.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from functools import partial
from typing import TYPE_CHECKING

from onsite.execution.executor import Observer, RunObserver, safely
from onsite.execution.stop import Stop
from onsite.execution.trace import Reallocation, Step, StepStart

if TYPE_CHECKING:
    from onsite.runs.result import Plan
    from onsite.runs.robots import Robots


@dataclass(frozen=True)
class RunHooks:
    """``stage(text)`` as the run enters decomposing, allocating, executing; ``plan(plan)`` for
    each plan made; ``robots(robots)`` once the provider has them, returning an observer for the
    steps (or None); ``observer`` told of each step; ``stop`` ends the run when set."""

    stage: Callable[[str], None] | None = None
    plan: Callable[[Plan], None] | None = None
    robots: Callable[[Robots], Observer | None] | None = None
    observer: Observer | None = None
    stop: Stop | None = None

    def tell_stage(self, text: str) -> None:
        if (stage := self.stage) is not None:
            safely(lambda: stage(text), "a stage")

    def tell_plan(self, made: Plan) -> None:
        if (plan := self.plan) is not None:
            safely(lambda: plan(made), "a plan")

    def observer_for(self, robots: Robots) -> Observer | None:
        """Every observer of this run (the hook's and the one ``robots`` returned) as one, told
        of the robots' time scales where known."""
        found: list[Observer | None] = [self.observer]
        if (told := self.robots) is not None:
            found.append(_quietly_asked(told, robots))
        observers = [o for o in found if o is not None]
        if not observers:
            return None
        both = Observers(observers)
        if robots.time_scales is not None:
            scales = robots.time_scales
            safely(lambda: both.time_scales(scales), "the robots' time scales")
        return both


def _quietly_asked(told: Callable[[Robots], Observer | None], robots: Robots) -> Observer | None:
    """The robots hook's observer; a failing hook is logged and gives none."""
    answer: list[Observer | None] = [None]
    safely(lambda: answer.__setitem__(0, told(robots)), "the robots")
    return answer[0]


class Observers(RunObserver):
    """Several observers as one: each is told everything it can hear (a plain ``Observer`` the
    ends only), each failure logged alone."""

    def __init__(self, observers: Sequence[Observer]) -> None:
        self.observers = list(observers)

    def __call__(self, robot: str, event: Step | Reallocation) -> None:
        for o in self.observers:
            safely(partial(o, robot, event), robot)

    def step_started(self, robot: str, start: StepStart) -> None:
        for o in self._run_observers():
            safely(partial(o.step_started, robot, start), f"{robot}'s step start")

    def run_started(self, started_at: float) -> None:
        for o in self._run_observers():
            safely(partial(o.run_started, started_at), "the run's start")

    def time_scales(self, scales: Mapping[str, float]) -> None:
        for o in self._run_observers():
            safely(partial(o.time_scales, scales), "the robots' time scales")

    def _run_observers(self) -> list[RunObserver]:
        return [o for o in self.observers if isinstance(o, RunObserver)]
