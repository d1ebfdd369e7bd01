"""The adaptive sequencer: Bayesian search, several objects per trip, hand-over when in vain.

Per subtask the robot keeps a ``Belief`` of where the object is and searches the most probable
place next (a place where it was not detected becomes less probable, so the order follows the
search). When its likely places are exhausted it asks, once, for the subtask to move to a robot
more likely to find it; if none is, it searches its remaining places, then ends not found.
A robot of capacity k keeps searching for its next subtask while carrying, up to k objects,
then delivers them all in one trip (whenever it is in the gather room it puts down all it
carries before it searches on). Detections go on a ``Board`` every robot reads (a scout's
sightings are fetched by the capable robots).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

from onsite.context import RobotView
from onsite.core.skills import Outcome, OutcomeKind, Skill, SkillCall
from onsite.core.tasks import Subtask, SubtaskResult, SubtaskStatus
from onsite.planning.allocate.cost import CostModel
from onsite.planning.sequence.belief import Belief
from onsite.planning.sequence.grounded import Job, Retries, SubtaskQueue, hands_full, retries_spent

HandOver = Callable[[str, Subtask, list[str], bool], str | None]
Sighted = Callable[[str, Subtask, str], None]


@dataclass
class Board:
    """What every robot's detections have shown so far: object -> place."""

    found: dict[str, str] = field(default_factory=dict)


@dataclass
class _Search(Job):
    belief: Belief = field(default_factory=lambda: Belief({}, 1.0))
    step: Skill = Skill.NAVIGATION
    target: str = ""
    failures: int = 0
    asked: bool = False


def _retries() -> Retries:
    return Retries(navigation=4, object_detection=0, pick=4, place=4)


LOOKS = 3  # a miss lowers a place's belief; a likely place is looked at again about this often


def search_tries() -> dict[Skill, int]:
    """How often this sequencer tries each skill before it gives up (for the cost model's
    P(success)): its retries plus one; detection as often as a likely place is looked at."""
    r = _retries()
    return {Skill.NAVIGATION: r.navigation + 1, Skill.OBJECT_DETECTION: LOOKS,
            Skill.PICK: r.pick + 1, Skill.PLACE: r.place + 1}


@dataclass
class BeliefSequencer(SubtaskQueue):
    """The adaptive sequencer of a robot able to retrieve."""

    view: RobotView
    model: CostModel = field(default_factory=CostModel)
    retries: Retries = field(default_factory=_retries)
    threshold: float = 0.05
    board: Board = field(default_factory=Board)
    handover: HandOver | None = None
    misses: dict[str, Mapping[str, int]] = field(default_factory=dict)
    here: str = ""
    _queue: list[Subtask] = field(default_factory=list)
    _job: _Search | None = None
    _done: list[SubtaskResult] = field(default_factory=list)
    _carried: list[Job] = field(default_factory=list)
    _fails: int = 0
    _full: bool = False
    """The robot said its hands are full: deliver what it carries before the next pick."""

    def __post_init__(self) -> None:
        self.here = self.here or self.view.start

    def belief_of(self, obj: str) -> Belief:
        """The belief a new search for ``obj`` starts from (a sighting makes it certain)."""
        seen = self.board.found.get(obj)
        if seen is not None and self.view.map.has(seen):
            return Belief.certain(seen)
        belief = Belief.prior(self.view, obj, self.model)
        for place, n in self.misses.get(obj, {}).items():  # others' fruitless searches
            for _ in range(n):
                belief.missed(place, self.model.miss_rate)
        belief.visits.clear()
        return belief

    def next_call(self) -> SkillCall | None:
        """Deliver when full (or out of work), else the next step of the current search."""
        if self._carried and (self._is_full() or self.here == self.view.gather or
                              (self._job is None and not self._queue)):
            return self._delivery()  # at the gather room, everything carried is put down
        job = self._current()
        if job is None:
            return self._delivery() if self._carried else None
        if job.step is Skill.NAVIGATION:
            return self.view.navigation(job.target)
        return SkillCall(skill=job.step, argument=job.subtask.object)

    def observe(self, call: SkillCall, outcome: Outcome) -> None:
        """Advance, update the belief, or retry; see the module notes."""
        if call.skill is Skill.PLACE or (call.skill is Skill.NAVIGATION and call.argument ==
                                         self.view.gather and self._delivering()):
            self._observe_delivery(call, outcome)
        elif self._job is not None:
            self._observe_search(self._job, call, outcome)

    def unfinished(self) -> list[Subtask]:
        return ([self._job.subtask] if self._job else []) + list(self._queue)

    def drop_unfinished(self) -> list[Subtask]:
        out = self.unfinished()
        for job in self._carried:
            job.result.status = SubtaskStatus.FAILED
            job.result.reason = "robot halted while carrying the object: lost in transit"
            self._done.append(job.result)
        self._job, self._queue, self._carried = None, [], []
        return out

    def results(self) -> list[SubtaskResult]:
        pending = [j.result for j in self._carried] + ([self._job.result] if self._job else [])
        return self._done + pending + [self._result(st) for st in self._queue]

    def tell(self, obj: str, place: str) -> None:
        """Another robot saw ``obj`` at ``place``: search there first."""
        job = self._job
        if job is not None and job.subtask.object == obj and job.step is not Skill.PICK \
                and self.view.map.has(place):
            job.belief = Belief.certain(place)
            self._plan(job)

    def _is_full(self) -> bool:
        return self._full or len(self._carried) >= max(self.view.capacity, 1)

    def _delivering(self) -> bool:
        return bool(self._carried) and (self._is_full() or (self._job is None and not self._queue))

    def _delivery(self) -> SkillCall:
        if self.here != self.view.gather:
            return self.view.navigation(self.view.gather)
        return SkillCall(skill=Skill.PLACE, argument=self.view.gather)

    def _current(self) -> _Search | None:
        while self._job is None and self._queue:
            st = self._queue.pop(0)
            self._job = _Search(subtask=st, result=self._result(st), belief=self.belief_of(st.object))
            self._plan(self._job)
        return self._job

    def _plan(self, job: _Search) -> None:
        """Choose the next place from the belief; hand over or give up when none is left."""
        target = job.belief.next_place(self.view, self.here, self.threshold)
        if target is None and not job.asked:
            job.asked = True  # likely places exhausted: to a robot likely to find it, if any
            if self._handed(job, strict=True):
                return
        if target is None:
            target = job.belief.next_place(self.view, self.here, self.threshold, likely_only=False)
        if target is None and self._handed(job, strict=False):  # everything searched
            return
        if target is None:
            tried = ", ".join(dict.fromkeys(job.result.places_tried)) or "none reachable"
            self._end(job, f"{job.subtask.object} not found in any likely place (searched: {tried})")
            return
        job.target, job.failures, job.step = target, 0, Skill.NAVIGATION
        if target == self.here:  # already there: look again without moving
            job.step = Skill.OBJECT_DETECTION
            job.result.places_tried.append(target)

    def _handed(self, job: _Search, strict: bool) -> bool:
        """Ask to move the subtask to another robot; True (and forgotten here) if it moved."""
        if self.handover is None or self._job is not job:
            return False
        if self.handover(self.robot, job.subtask, list(job.result.places_tried), strict) is None:
            return False
        self._job = None
        return True

    def _observe_search(self, job: _Search, call: SkillCall, outcome: Outcome) -> None:
        if outcome.ok:
            self._advance(job, call)
            return
        if call.skill is Skill.PICK and outcome.kind is OutcomeKind.HANDS_FULL:
            self._hands_full(job)
            return
        if not retries_spent(job, self.retries, call.skill):
            return
        if call.skill is Skill.NAVIGATION:
            job.belief.visits[job.target] = job.belief.visits.get(job.target, 0) + 1
        else:  # not detected (or could not be picked): Bayes' rule with the miss rate
            job.belief.missed(self.here, self.model.miss_rate)
        self._plan(job)

    def _advance(self, job: _Search, call: SkillCall) -> None:
        job.failures = 0
        if call.skill is Skill.NAVIGATION:
            self.here = call.argument
            job.result.places_tried.append(call.argument)
            job.step = Skill.OBJECT_DETECTION
        elif call.skill is Skill.OBJECT_DETECTION:
            job.belief.found(self.here)
            self.board.found[job.subtask.object] = self.here
            job.step = Skill.PICK
        elif call.skill is Skill.PICK:
            job.carrying = True
            self._carried.append(job)
            self._job = None

    def _observe_delivery(self, call: SkillCall, outcome: Outcome) -> None:
        if outcome.ok:
            self._fails = 0
            if call.skill is Skill.NAVIGATION:
                self.here = call.argument
            else:
                self._deliver_first(SubtaskStatus.DELIVERED, None)
            return
        self._fails += 1
        if self._fails > self.retries.limit(call.skill):
            self._fails = 0
            reason = f"{call.skill.value} failed: {outcome.reason or 'failed'}"
            for _ in range(len(self._carried) if call.skill is Skill.NAVIGATION else 1):
                self._deliver_first(SubtaskStatus.FAILED, reason)

    def _deliver_first(self, status: SubtaskStatus, reason: str | None) -> None:
        job = self._carried.pop(0)
        job.result.status, job.result.reason = status, reason
        self._done.append(job.result)
        self._full = self._full and bool(self._carried)

    def _hands_full(self, job: _Search) -> None:
        """A pick refused for full hands: no retry. Carrying this run's objects, deliver them and
        come back to where this one was seen; holding something else, the subtask ends."""
        if not self._carried:
            self._end(job, hands_full(self.robot, job.subtask.object, self.here))
            return
        self._full = True
        job.belief, job.target, job.failures = Belief.certain(self.here), self.here, 0
        job.step = Skill.NAVIGATION

    def _end(self, job: _Search, reason: str) -> None:
        job.result.status, job.result.reason = SubtaskStatus.FAILED, reason
        self._done.append(job.result)
        if self._job is job:
            self._job = None
