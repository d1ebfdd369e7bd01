"""Grounded sequencing: one robot's next skill call, from its knowledge and the last outcome.

Per subtask: navigation(place) -> object_detection(object) -> pick(object) ->
navigation(gather) -> place(gather), trying places most likely first (ties broken by travel
distance). A failed skill is retried a bounded number of times, then the next place is tried;
when every place is exhausted the subtask fails with a reason.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any, ClassVar, Protocol

from onsite.context import RobotView
from onsite.core.skills import Outcome, OutcomeKind, Skill, SkillCall
from onsite.core.tasks import Sequencer, Subtask, SubtaskResult, SubtaskStatus
from onsite.planning.search import search_order

__all__ = ["GroundedSequencer", "Job", "Retries", "Sequencer", "SubtaskQueue", "SubtaskResult",
           "SubtaskStatus", "hands_full", "retries_spent"]


@dataclass
class Job:
    """The subtask a sequencer is working on, its result so far, and whether it is carried."""

    subtask: Subtask
    result: SubtaskResult
    carrying: bool = False


class SubtaskQueue:
    """What every sequencer shares: its robot's view, the subtasks waiting, the current job and
    the ended results; handing work back when the robot halts."""

    blocking: ClassVar[bool] = True
    """Its next call may take a while (a model, a search): asked off the loop in real time."""
    view: RobotView
    _queue: list[Subtask]
    _done: list[SubtaskResult]
    _job: Job | None

    @property
    def robot(self) -> str:
        return self.view.id

    def add(self, subtask: Subtask) -> None:
        self._queue.append(subtask)

    def waiting(self) -> list[Subtask]:
        """Subtasks queued and not yet started."""
        return list(self._queue)

    def withdraw(self, subtask: str) -> Subtask | None:
        """Take a queued, not yet started subtask away (another robot will do it)."""
        for i, st in enumerate(self._queue):
            if st.id == subtask:
                return self._queue.pop(i)
        return None

    def unfinished(self) -> list[Subtask]:
        """Subtasks not yet ended (the current one unless its object is being carried)."""
        current = [self._job.subtask] if self._job and not self._job.carrying else []
        return current + list(self._queue)

    def drop_unfinished(self) -> list[Subtask]:
        """Hand back the unfinished subtasks (for reallocation) and forget them here."""
        out = self.unfinished()
        if self._job is not None and self._job.carrying:
            self._finish(SubtaskStatus.FAILED, "robot halted while carrying the object: lost in transit")
        self._job, self._queue = None, []
        return out

    def results(self) -> list[SubtaskResult]:
        pending = [self._job.result] if self._job else []
        return self._done + pending + [self._result(st) for st in self._queue]

    def _result(self, st: Subtask) -> SubtaskResult:
        return SubtaskResult(subtask=st.id, object=st.object, robot=self.robot)

    def _finish(self, status: SubtaskStatus, reason: str | None) -> None:
        """End the current job with ``status``."""
        if self._job is None:
            return
        self._job.result.status, self._job.result.reason = status, reason
        self._done.append(self._job.result)
        self._job = None


@dataclass
class Retries:
    """How often a failed skill is tried again before moving on."""

    navigation: int = 2
    object_detection: int = 1
    pick: int = 2
    place: int = 2

    def limit(self, skill: Skill) -> int:
        return int(getattr(self, skill.value))


class _Counts(Protocol):
    failures: int


def hands_full(robot: str, obj: str, place: str) -> str:
    """Why a subtask ends when the robot's hands are full of something no subtask gave it."""
    return (f"{obj} seen at {place}, but {robot}'s hands are full: it holds something this run "
            "did not give it (no retry)")


def retries_spent(job: _Counts, retries: Retries, skill: Skill) -> bool:
    """Count a failed call; True once it has failed more often than its retries allow."""
    job.failures += 1
    return job.failures > retries.limit(skill)


@dataclass
class _Job(Job):
    places: list[str] = field(default_factory=list)
    step: Skill = Skill.NAVIGATION
    failures: int = 0


@dataclass
class GroundedSequencer(SubtaskQueue):
    """The knowledge-grounded sequencer for one robot (no language model)."""

    blocking: ClassVar[bool] = False
    """Its next call takes microseconds: a real-time run asks it on the event loop."""
    view: RobotView
    retries: Retries = field(default_factory=Retries)
    here: str = ""
    _queue: list[Subtask] = field(default_factory=list)
    _job: _Job | None = None
    _done: list[SubtaskResult] = field(default_factory=list)

    def __init_subclass__(cls, **kwargs: Any) -> None:
        """A subclass with its own ``next_call`` may think for a while (a model, a search): it
        is asked off the loop unless it says otherwise."""
        super().__init_subclass__(**kwargs)
        if "next_call" in cls.__dict__ and "blocking" not in cls.__dict__:
            cls.blocking = True

    def __post_init__(self) -> None:
        self.here = self.here or self.view.start

    def next_call(self) -> SkillCall | None:
        """The next skill call, or None when every subtask has ended."""
        job = self._current()
        if job is None:
            return None
        if job.step is Skill.NAVIGATION:
            target = self.view.gather if job.carrying else job.places[0]
            return self.view.navigation(target)
        if job.step is Skill.PLACE:
            return SkillCall(skill=Skill.PLACE, argument=self.view.gather)
        return SkillCall(skill=job.step, argument=job.subtask.object)

    def observe(self, call: SkillCall, outcome: Outcome) -> None:
        """Advance on success; on failure retry, then try the next place, then give up."""
        job = self._job
        if job is None:
            return
        if outcome.ok:
            self._advance(job, call)
            return
        if call.skill is Skill.PICK and outcome.kind is OutcomeKind.HANDS_FULL:
            self._finish(SubtaskStatus.FAILED, hands_full(self.robot, job.subtask.object, self.here))
            return
        if retries_spent(job, self.retries, call.skill):
            self._give_up_step(job, call, outcome.reason or "failed")

    def _current(self) -> _Job | None:
        while self._job is None and self._queue:
            st = self._queue.pop(0)
            places = search_order(self.view, st.object, self.here)
            self._job = _Job(subtask=st, places=places, result=self._result(st))
            if not places:
                self._finish(SubtaskStatus.FAILED, "the robot knows no places")
        return self._job

    def _advance(self, job: _Job, call: SkillCall) -> None:
        job.failures = 0
        if call.skill is Skill.NAVIGATION:
            self.here = call.argument
            if not job.carrying:
                job.result.places_tried.append(call.argument)
            job.step = Skill.PLACE if job.carrying else Skill.OBJECT_DETECTION
        elif call.skill is Skill.OBJECT_DETECTION:
            job.step = Skill.PICK
        elif call.skill is Skill.PICK:
            job.carrying, job.step = True, Skill.NAVIGATION
        else:
            self._finish(SubtaskStatus.DELIVERED, None)

    def _give_up_step(self, job: _Job, call: SkillCall, reason: str) -> None:
        if job.carrying:
            self._finish(SubtaskStatus.FAILED, f"{call.skill.value} failed: {reason}")
            return
        job.places.pop(0)
        job.failures, job.step = 0, Skill.NAVIGATION
        if not job.places:
            tried = ", ".join(job.result.places_tried) or "none reachable"
            self._finish(SubtaskStatus.FAILED,
                         f"{job.subtask.object} not found in any place (searched: {tried})")
