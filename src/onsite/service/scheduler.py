"""The service's scheduler: tasks are planned one at a time in the order of their priority,
then each runs on the fleet as soon as every robot of its plan is free, so tasks on disjoint
robots run concurrently and a robot never runs two tasks' skills at once.

A task waiting for robots reserves them: a later task that needs one of them waits behind it
(no task starves); one on other robots starts at once. A task that cannot be done is refused as
soon as it is planned, saying why.
"""

from __future__ import annotations

import asyncio
import contextlib
import logging
import time
from dataclasses import dataclass, field
from pathlib import Path

from onsite.execution.stop import Stop
from onsite.service.events import Events
from onsite.service.execute import StepLog, run_task
from onsite.service.household import Household, Lookout
from onsite.service.planning import Planners, plan_task
from onsite.service.store import TaskStore
from onsite.service.tasks import Task, TaskState

log = logging.getLogger(__name__)
CANCELLED = "cancelled by a request"
SHUTDOWN = "the service stopped"
ALL = 10**9
"""No limit: the scheduler sees every task in the states it asks for."""


class Conflict(Exception):
    """A request the task's state does not allow (cancelling an ended task)."""


@dataclass
class Running:
    """A task on the robots: its stop, and its run once started."""

    stop: Stop = field(default_factory=Stop)
    task: asyncio.Task[None] | None = None


class Scheduler:
    """Plans queued tasks and runs them on the household's robots."""

    def __init__(self, store: TaskStore, household: Household, lookout: Lookout,
                 planners: Planners, events: Events, journals: Path) -> None:
        self.store, self.household, self.lookout = store, household, lookout
        self.planners, self.events, self.journals = planners, events, journals
        self.busy: dict[str, int] = {}
        self.running: dict[int, Running] = {}
        self.cancelling: set[int] = set()
        self._wake = {"plan": asyncio.Event(), "dispatch": asyncio.Event()}
        self._loops: list[asyncio.Task[None]] = []

    async def start(self) -> None:
        """Take up where the service left off: a task being planned is planned again, a task
        that was running resumes from its journal; then plan and dispatch."""
        for task in self.store.tasks([TaskState.PLANNING], ALL):
            self.store.update(task.id, state=TaskState.QUEUED, reason="planned again after a restart")
        for task in self.store.tasks([TaskState.RUNNING], ALL):
            if self.household.fresh:  # its world and robots are new: nothing of its run is left
                self._requeue(task.id, "queued again: its fleet was started afresh (the service "
                                       "and its fleet had stopped); it runs again from the start")
            else:
                self._launch(task, resumed=True)
        self._loops = [asyncio.create_task(self._plan_loop()), asyncio.create_task(self._dispatch_loop())]

    async def close(self) -> None:
        """Stop planning and dispatching; stop each run (its calls cancelled) and queue its task
        again: it runs from the start at the next start."""
        for loop in self._loops:
            loop.cancel()
        for running in list(self.running.values()):
            running.stop.set(SHUTDOWN)
        runs = [r.task for r in self.running.values() if r.task is not None]
        with contextlib.suppress(asyncio.TimeoutError):
            await asyncio.wait_for(asyncio.gather(*runs, return_exceptions=True), 15.0)
        for loop in self._loops:
            with contextlib.suppress(asyncio.CancelledError):
                await loop

    def submit(self, instruction: str, planner: str | None, priority: int) -> Task:
        task = self.store.add(instruction, self.planners.check(planner), priority)
        self._changed(task.id)
        return task

    def cancel(self, task_id: int) -> Task:
        """Cancel a task: at once when queued, once planned when planning, by stopping its run
        (every call in flight cancelled) when running; an ended one is a ``Conflict``."""
        task = self.store.get(task_id)
        if task.state.ended:
            raise Conflict(f"task {task_id} has already ended ({task.state.value}): nothing to cancel")
        if task.state is TaskState.RUNNING and task_id in self.running:
            self.cancelling.add(task_id)
            self.running[task_id].stop.set(CANCELLED)
        elif task.state is TaskState.PLANNING:
            self.cancelling.add(task_id)
        else:
            self._end(task_id, TaskState.CANCELLED, CANCELLED)
        return self.store.get(task_id)

    def _requeue(self, task_id: int, reason: str) -> None:
        self.store.clear_steps(task_id)
        self.store.update(task_id, state=TaskState.QUEUED, plan=None, robots=[], started=None,
                          reason=reason)

    def _changed(self, task_id: int) -> None:
        task = self.store.get(task_id)
        self.events.publish("task", id=task_id, state=task.state.value, reason=task.reason,
                            robots=task.robots)
        for wake in self._wake.values():
            wake.set()

    def _end(self, task_id: int, state: TaskState, reason: str) -> None:
        self.store.update(task_id, state=state, reason=reason, finished=round(time.time(), 3))
        self._changed(task_id)

    async def _plan_loop(self) -> None:
        """Plan the next queued task without a plan (highest priority, then oldest), one at a time."""
        while True:
            task = self._next_to_plan()
            if task is None:
                await self._sleep("plan")
                continue
            await self._plan(task)

    def _next_to_plan(self) -> Task | None:
        waiting = [t for t in self.store.tasks([TaskState.QUEUED], ALL) if t.plan is None]
        return min(waiting, key=lambda t: (-t.priority, t.id), default=None)

    async def _plan(self, task: Task) -> None:
        self.store.update(task.id, state=TaskState.PLANNING, reason="")
        self._changed(task.id)
        try:
            planned, refusal = await plan_task(task, self.lookout, self.planners, self.backlog(),
                                               self.claimed())
        except Exception as err:  # a planner or model failure ends this task, not the service
            log.warning("task %d: planning failed: %s", task.id, err)
            self._end(task.id, TaskState.FAILED, f"planning failed: {err}")
            return
        if task.id in self.cancelling:
            self.cancelling.discard(task.id)
            self._end(task.id, TaskState.CANCELLED, CANCELLED)
        elif refusal:
            self.store.update(task.id, plan=planned, planned=round(time.time(), 3))
            self._end(task.id, TaskState.REFUSED, refusal)
        else:
            assert planned is not None
            robots = sorted({a.robot for a in planned.allocation.values()})
            self.store.update(task.id, state=TaskState.QUEUED, plan=planned, robots=robots,
                              planned=round(time.time(), 3), reason="planned")
            self._changed(task.id)

    def backlog(self) -> dict[str, float]:
        """Each robot's queued work: the expected seconds of the subtasks given to it by the
        tasks planned and waiting or running (a running one counted whole)."""
        work: dict[str, float] = {}
        for task in self.store.tasks([TaskState.QUEUED, TaskState.RUNNING], ALL):
            for a in (task.plan.allocation.values() if task.plan else ()):
                work[a.robot] = work.get(a.robot, 0.0) + (a.expected_cost or 0.0)
        return work

    def claimed(self) -> dict[str, int]:
        """The objects the tasks planned and waiting or running are fetching, and by which task."""
        return {st.object: task.id for task in self.store.tasks([TaskState.QUEUED, TaskState.RUNNING], ALL)
                if task.plan for st in task.plan.decomposition.subtasks}

    async def _dispatch_loop(self) -> None:
        while True:
            self._dispatch()
            await self._sleep("dispatch")

    def _dispatch(self) -> None:
        """Start every planned task whose robots are free and not reserved by a task before it."""
        planned = [t for t in self.store.tasks([TaskState.QUEUED], ALL) if t.plan is not None]
        reserved: dict[str, int] = dict(self.busy)
        for task in sorted(planned, key=lambda t: (-t.priority, t.id)):
            taken = {r: reserved[r] for r in task.robots if r in reserved}
            if not taken:
                self._launch(task)
            else:
                reason = "waiting for " + ", ".join(f"{r} (task {t})" for r, t in sorted(taken.items()))
                if reason != task.reason:
                    self.store.update(task.id, reason=reason)
                    self._changed(task.id)
            for r in task.robots:
                reserved.setdefault(r, task.id)

    def _launch(self, task: Task, resumed: bool = False) -> None:
        for r in task.robots:
            self.busy[r] = task.id
        journal = self.journals / f"task-{task.id}.jsonl"
        running = Running()
        fields: dict[str, object] = {"state": TaskState.RUNNING, "journal": str(journal),
                                     "reason": "resumed after a restart" if resumed else ""}
        if not resumed:
            fields["started"] = round(time.time(), 3)
        self.store.update(task.id, **fields)
        running.task = asyncio.create_task(self._run(self.store.get(task.id), journal, running.stop,
                                                     resumed))
        self.running[task.id] = running
        self._changed(task.id)
        self.events.publish("robots", busy=dict(self.busy))

    async def _run(self, task: Task, journal: Path, stop: Stop, resumed: bool) -> None:
        try:
            self.store.clear_steps(task.id)
            state, reason, result = await run_task(
                task, self.planners.make(task.planner), self.household, journal, stop, resumed,
                StepLog(task.id, self.store, self.events))
        except Exception as err:  # a failed run ends its task, never the service
            log.exception("task %d failed", task.id)
            state, reason, result = TaskState.FAILED, f"the run failed: {err}", None
        finally:
            self.running.pop(task.id, None)
            for r in task.robots:
                if self.busy.get(r) == task.id:
                    del self.busy[r]
        self.events.publish("robots", busy=dict(self.busy))
        if stop.reason == SHUTDOWN:
            self._requeue(task.id, "queued again: the service stopped during its run; it runs "
                                   "again from the start")
            return
        self.cancelling.discard(task.id)
        if result is not None:
            self.store.update(task.id, result=result)
        self._end(task.id, state, reason)

    async def _sleep(self, loop: str) -> None:
        """Until something changes (or a second passes) for the planning or dispatching loop."""
        wake = self._wake[loop]
        with contextlib.suppress(asyncio.TimeoutError):
            await asyncio.wait_for(wake.wait(), 1.0)
        wake.clear()
