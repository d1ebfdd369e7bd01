"""Idle robots look out for what others search in vain: the optimal planner's re-planning.

An object no robot has seen may be in any zone, and a hand-over searches the zones one after
another. Here a robot with nothing left to do looks out for the objects other robots are still
searching (objects their robot has not seen, or subtasks already handed over), in its own zone
when it may be there: it visits its places most promising first, as a scout does, and a sighting
goes on the board and moves the subtask to the robot that fetches it soonest, even from a robot
in the middle of its search (a ``LookoutSequencer`` gives up a search it has not found yet).
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

from onsite.context import RobotView
from onsite.core.skills import Outcome, Skill, SkillCall
from onsite.core.tasks import Sequencer, Subtask
from onsite.planning.adapt.adaptation import Adaptation
from onsite.planning.adapt.scout import ScoutSequencer
from onsite.planning.allocate.cost import FLOOR, distance, in_zone, reliability
from onsite.planning.planners.sharing import gives_up, untaken
from onsite.planning.sequence.belief import Belief
from onsite.planning.sequence.belief_sequencer import BeliefSequencer, Sighted, _Search

MIN_CHANCE = 0.02  # a robot looks out for an object only if it may be in its zone this likely
NAV_TRIES = 4  # failed trips to a place before a lookout or scout gives it up
DELIVER_FIRST = 0.5  # carrying, a robot delivers before a search less likely than this in its zone
TIE = 2e-3  # below the search's resolution (3 decimals): it orders only places about as likely
FleetBelief = Callable[[str], Mapping[str, float]]
Missed = Callable[[str, str, str], None]  # robot, object, place


def fleet_prior(view: RobotView, obj: str, belief: Mapping[str, float]) -> Belief:
    """The fleet's belief about ``obj`` as one robot's search belief over its places; between
    places about as likely (``TIE``), the one where the robot itself saw the object comes first."""
    inside, places = in_zone(view, belief)
    rooms = list(dict.fromkeys([*view.places, *view.map.rooms]))
    mass = {r: max(inside * places.get(r, 0.0), FLOOR * inside) for r in rooms}
    ranked = view.knowledge.ranked_places(obj)
    if ranked and ranked[0][0] in mass:
        mass[ranked[0][0]] += TIE * inside
    total = sum(mass.values())
    if total > 1.0:
        mass = {r: p / total for r, p in mass.items()}
    return Belief(mass, max(1.0 - sum(mass.values()), 0.0))


@dataclass
class LookoutSequencer(BeliefSequencer):
    """A belief sequencer that, with nothing left to do, looks out for others' objects."""

    _lookouts: list[Subtask] = field(default_factory=list)
    _beliefs: dict[str, Belief] = field(default_factory=dict)
    _visited: set[str] = field(default_factory=set)
    _looking: list[Subtask] = field(default_factory=list)
    _scouting: bool = False
    fleet: FleetBelief | None = None
    """The fleet's belief about an object (every robot's knowledge), else its own knowledge."""
    missed: Missed | None = None
    """Told of each look that missed (the run's adaptation sets it)."""
    _spotted: set[str] = field(default_factory=set)
    """Objects it detected where it stands while looking out (picked without a second look)."""
    _heard: dict[str, Counter[str]] = field(default_factory=dict)
    """Every searcher's looks that missed: object -> place -> how often."""
    sighted: Sighted | None = None
    """Told of a sighting (the run's adaptation sets it)."""
    taken: Callable[[str], set[str]] | None = None
    """The places other searchers of the fleet have looked at or are heading to."""
    target: str = ""
    looked_for: set[str] = field(default_factory=set)
    """Subtasks this robot has looked out for (never twice)."""
    _nav_failed: Counter[str] = field(default_factory=Counter)
    """Failed trips per place while looking out (a place is given up after ``NAV_TRIES``)."""

    def look_out(self, subtask: Subtask, misses: Mapping[str, int]) -> None:
        """Look for the subtask's object in this robot's places when idle (``misses``: every
        robot's fruitless visits per place so far)."""
        belief = self.belief_of(subtask.object)
        for place, n in misses.items():
            for _ in range(n):
                belief.missed(place, self.model.miss_rate)
        self.looked_for.add(subtask.id)
        self._lookouts.append(subtask)
        self._beliefs[subtask.id] = belief

    def heard_miss(self, obj: str, place: str) -> None:
        """Another searcher looked for ``obj`` at ``place`` in vain: Bayes' rule here too."""
        self._heard.setdefault(obj, Counter())[place] += 1
        job = self._job
        if job is not None and job.subtask.object == obj and job.step is not Skill.PICK:
            job.belief.missed(place, self.model.miss_rate)
        for st in self._lookouts:
            if st.object == obj:
                self._beliefs[st.id].missed(place, self.model.miss_rate)

    def claimed(self) -> set[str]:
        """The places it has looked at or is heading to, scouting or searching."""
        job = self._job
        mine = set(job.result.places_tried) | {job.target} if job is not None else set()
        return self._visited | {self.target} | mine

    def belief_of(self, obj: str) -> Belief:
        """As the base's, from the fleet's belief when given one."""
        belief = super().belief_of(obj)
        if self.fleet is None or (obj in self.board.found and belief.places.keys() ==
                                  {self.board.found[obj]}):
            return belief
        return fleet_prior(self.view, obj, self._posterior(obj))

    def _posterior(self, obj: str) -> dict[str, float]:
        """The fleet's belief after every look that missed so far, anywhere (Bayes' rule over
        all rooms, so that zones searched in vain make the others likelier)."""
        assert self.fleet is not None
        out = dict(self.fleet(obj))
        for place, n in self._heard.get(obj, {}).items():
            if place in out:
                out[place] *= self.model.miss_rate ** n
        total = sum(out.values())
        return {r: p / total for r, p in out.items()} if total > 0 else out

    def withdraw(self, subtask: str) -> Subtask | None:
        """A queued subtask, or the one being searched and not yet found here."""
        st = super().withdraw(subtask)
        job = self._job
        if st is None and job is not None and job.subtask.id == subtask and \
                job.step is not Skill.PICK:
            self._job = None
            return job.subtask
        return st

    def next_call(self) -> SkillCall | None:
        if self._delivers_first():
            self._scouting = False
            return self._delivery()
        call = super().next_call()
        self._scouting = call is None
        return self._scout() if self._scouting else call

    def _delivers_first(self) -> bool:
        """Carrying, between searches, with the next one unlikely in this robot's zone: what it
        carries is delivered first rather than carried through a long search."""
        if not self._carried or self._job is not None or not self._queue or self._is_full():
            return False
        return sum(self.belief_of(self._queue[0].object).places.values()) < DELIVER_FIRST

    def _delivering(self) -> bool:
        return super()._delivering() or self._delivers_first()

    def _plan(self, job: _Search) -> None:
        """As the base's; between places about as likely, one no other searcher has taken."""
        super()._plan(job)
        if self._job is job and job.step is Skill.NAVIGATION and self.taken is not None:
            job.target = untaken(job.belief, self.view, self.here, job.target,
                                 self.taken(self.robot))

    def observe(self, call: SkillCall, outcome: Outcome) -> None:
        if not self._scouting:
            super().observe(call, outcome)
            if call.skill is Skill.OBJECT_DETECTION and not outcome.ok:
                self._told_miss(call.argument)
            return
        if call.skill is Skill.NAVIGATION:
            if outcome.ok or gives_up(self._nav_failed, call.argument, NAV_TRIES):
                self._visited.add(call.argument)
            if outcome.ok:
                self.here, self._spotted = call.argument, set()
                self._looking = [st for st in self._open()
                                 if self._beliefs[st.id].places.get(self.here, 0.0) > 0.0]
            return
        if not self._looking:
            return
        st = self._looking.pop(0)
        if not outcome.ok:
            self._beliefs[st.id].missed(self.here, self.model.miss_rate)
            self._told_miss(st.object)
            return
        self.board.found[st.object] = self.here
        self._spotted.add(st.object)
        if self.sighted is not None:
            self.sighted(self.robot, st, self.here)

    def _current(self) -> _Search | None:
        """As the base's; a subtask just moved here for an object this robot has just spotted
        where it stands is picked without looking again."""
        fresh = self._job is None
        job = super()._current()
        if fresh and job is not None and job.subtask.object in self._spotted and \
                job.target == self.here and job.step is Skill.OBJECT_DETECTION:
            job.step = Skill.PICK
        return job

    def _told_miss(self, obj: str) -> None:
        """A look here missed: remembered, and told to the other searchers."""
        self._heard.setdefault(obj, Counter())[self.here] += 1
        if self.missed is not None:
            self.missed(self.robot, obj, self.here)

    def _open(self) -> list[Subtask]:
        return [st for st in self._lookouts if st.object not in self.board.found]

    def _scout(self) -> SkillCall | None:
        self._looking = [st for st in self._looking if st.object not in self.board.found]
        if self._looking:
            return SkillCall(skill=Skill.OBJECT_DETECTION, argument=self._looking[0].object)
        wanted = self._open()
        places = [p for p in dict.fromkeys([*self.view.places, *self.view.map.rooms])
                  if p not in self._visited]
        if not wanted or not places:
            self._lookouts = []
            return None

        taken = self.taken(self.robot) if self.taken is not None else set()

        def promise(place: str) -> tuple[bool, float, float]:
            mass = sum(self._beliefs[st.id].places.get(place, 0.0) for st in wanted)
            return place in taken, -round(mass, 3), distance(self.view, self.here, place)

        if self.here not in self._visited:  # look where it stands first
            self._visited.add(self.here)
            self._looking = [st for st in wanted if self._beliefs[st.id].places.get(self.here, 0.0)]
            if self._looking:
                return SkillCall(skill=Skill.OBJECT_DETECTION, argument=self._looking[0].object)
        self.target = min(places, key=promise)
        return self.view.navigation(self.target)


@dataclass
class SharingScout(ScoutSequencer):
    """A scout that leaves the places other searchers have taken for last."""

    taken: Callable[[str], set[str]] | None = None
    target: str = ""
    fleet: FleetBelief | None = None
    missed: Missed | None = None
    _nav_failed: Counter[str] = field(default_factory=Counter)

    def observe(self, call: SkillCall, outcome: Outcome) -> None:
        looked = self._looking[0].object if call.skill is Skill.OBJECT_DETECTION and \
            self._looking else None
        super().observe(call, outcome)
        if call.skill is Skill.NAVIGATION and not outcome.ok and \
                not gives_up(self._nav_failed, call.argument, NAV_TRIES):
            self._visited.discard(call.argument)  # not looked at yet: tried again
        if looked is not None and not outcome.ok and self.missed is not None:
            self.missed(self.robot, looked, self.here)

    def add(self, subtask: Subtask) -> None:
        super().add(subtask)
        if self.fleet is not None:
            self._beliefs[subtask.id] = fleet_prior(self.view, subtask.object,
                                                    self.fleet(subtask.object))

    def _next_place(self) -> str | None:
        others = (self.taken(self.robot) if self.taken is not None else set()) - self._visited
        self._visited |= others  # as if visited, while choosing
        try:
            place = super()._next_place()
        finally:
            self._visited -= others
        self.target = place if place is not None else (super()._next_place() or "")
        return self.target or None


@dataclass
class LookoutAdaptation(Adaptation):
    """The base's re-planning, and idle robots looking out for objects searched in vain."""

    searchers: dict[str, LookoutSequencer | SharingScout] = field(default_factory=dict)

    def attach(self, sequencers: Mapping[str, Sequencer]) -> None:
        super().attach(sequencers)
        self.searchers = {r: s for r, s in sequencers.items()
                          if isinstance(s, LookoutSequencer | SharingScout)}
        for seq in self.searchers.values():
            seq.taken, seq.missed = self.taken, self.heard
            if isinstance(seq, LookoutSequencer):
                seq.sighted = self.sighted

    def heard(self, robot: str, obj: str, place: str) -> None:
        """A look for ``obj`` at ``place`` missed: every other searcher's belief hears it."""
        for r, seq in self.searchers.items():
            if r != robot and isinstance(seq, LookoutSequencer):
                seq.heard_miss(obj, place)

    def taken(self, robot: str) -> set[str]:
        """Where the other lookouts and scouts have looked or are heading (so that searchers
        sharing a zone split it)."""
        out: set[str] = set()
        for r, s in self.searchers.items():
            if r != robot and r not in self.halted:
                out |= s.claimed() if isinstance(s, LookoutSequencer) else s._visited | {s.target}
        return out

    def when_idle(self, robot: str, now: float, free_at: Mapping[str, float]) -> bool:
        if super().when_idle(robot, now, free_at):
            return True
        me = self.fleet.get(robot)
        if not isinstance(me, LookoutSequencer) or robot in self.halted:
            return False
        wanted = self._searched_elsewhere(me)
        for st in wanted:
            me.look_out(st, self.misses(st.id))
        return bool(wanted)

    def _chance(self, seq: BeliefSequencer, obj: str, misses: Counter[str]) -> float:
        """The base's P(the robot finds and delivers ``obj``), in closed form: its belief's mass
        over its places after ``misses``, times its skills' reliability."""
        belief = seq.belief_of(obj)
        for place, n in misses.items():
            for _ in range(n):
                belief.missed(place, self.model.miss_rate)
        found = sum(belief.places.values()) * reliability(seq.view, self.model)
        return round(min(found, 1.0), 4)

    def _searched_elsewhere(self, me: LookoutSequencer) -> list[Subtask]:
        """Subtasks other robots hold and have not found that may be in ``me``'s zone, every
        fruitless search so far counted."""
        out = []
        for r, seq in self.fleet.items():
            if r == me.robot:
                continue
            for st in seq.unfinished():
                if st.id in me.looked_for or st.object in self.board.found:
                    continue
                if self._chance(me, st.object, self.misses(st.id)) >= MIN_CHANCE:
                    out.append(st)
        return out
