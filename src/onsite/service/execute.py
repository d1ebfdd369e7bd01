"""A planned task run on its robots through ``onsite.run`` with the fleet as the provider: its
plan given, journaled, resumed from that journal after a restart (every completed skill
answered from it); each step into the store and the event stream as it ends."""

from __future__ import annotations

from pathlib import Path

from onsite.errors import UsageError
from onsite.execution.executor import RunObserver
from onsite.execution.stop import Stop
from onsite.execution.trace import Reallocation, Step, StepStart
from onsite.fleet.run.journal import Recorded, read_journal
from onsite.planning import PlannerProtocol
from onsite.runs import GivenPlan, RunHooks, RunResult, run, run_spec
from onsite.service.events import Events
from onsite.service.household import Household
from onsite.service.store import TaskStore
from onsite.service.tasks import Task, TaskState, ended_as


class StepLog(RunObserver):
    """Each finished step of a task's robots into the store and the event stream."""

    def __init__(self, task_id: int, store: TaskStore, events: Events) -> None:
        self.task_id, self.store, self.events = task_id, store, events

    def __call__(self, robot: str, event: Step | Reallocation) -> None:
        if isinstance(event, Step):
            self.store.add_step(self.task_id, robot, event)
            self.events.publish("step", task=self.task_id, robot=robot, phase="finished",
                                step=event.model_dump(mode="json"))
        else:
            self.events.publish("reallocation", task=self.task_id, robot=robot,
                                move=event.model_dump(mode="json"))

    def step_started(self, robot: str, start: StepStart) -> None:
        self.events.publish("step", task=self.task_id, robot=robot, phase="started",
                            step=start.model_dump(mode="json"))


async def run_task(task: Task, planner: PlannerProtocol, household: Household, journal: Path,
                   stop: Stop, resumed: bool,
                   observer: StepLog) -> tuple[TaskState, str, RunResult | None]:
    """Run a planned task on its robots (``planner`` reallocates when one halts; resuming, its
    journaled calls are answered from the journal); its end state, the reason, the result."""
    assert task.plan is not None
    replay = _journaled(journal) if resumed else None
    spec = run_spec(instruction=task.instruction, planner=planner, journal=journal,
                    record_observations=household.observations,
                    given=GivenPlan(decomposition=task.plan.decomposition,
                                    allocation=task.plan.allocation))
    try:
        result = await run(spec, household.provider(task.robots, replay),
                           RunHooks(observer=observer, stop=stop))
    except UsageError as err:  # its robots not live within the wait, say
        return TaskState.FAILED, str(err), None
    reason = stop.reason if stop.is_set() else _summary(result)
    return ended_as(result.run_status), reason, result


def _journaled(path: Path) -> dict[str, list[Recorded]] | None:
    """The calls a journal holds (None: no journal yet, the run had not begun)."""
    if not path.is_file():
        return None
    try:
        return read_journal(path).calls
    except UsageError:  # no plan written yet: nothing ran
        return None


def _summary(result: RunResult) -> str:
    delivered = ", ".join(result.delivered) or "nothing"
    missing = "; ".join(f.note() for f in result.fates if f.fate != "delivered")
    return f"delivered {delivered}" + (f"; {missing}" if missing else "")
