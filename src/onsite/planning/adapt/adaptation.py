"""Plans that adapt during execution: hand-over, work taken by idle robots, scouts' sightings.

The executor calls ``attach`` once with the run's sequencers, ``when_idle`` when a robot has
nothing left, and drains ``take_moves`` after every step to trace each move and wake its
receiver. Every decision uses the robots' own knowledge through ``onsite.planning.allocate.cost``.
"""

from __future__ import annotations

from collections import Counter
from collections.abc import Mapping
from dataclasses import dataclass, field

from onsite.context import PlanningContext
from onsite.core.tasks import Sequencer, Subtask
from onsite.planning.adapt.scout import ScoutSequencer
from onsite.planning.allocate.cost import CostModel, estimate
from onsite.planning.sequence.belief_sequencer import BeliefSequencer, Board

FAIR_SHARE = 0.5  # of a zone's average chance left, for a last hand-over
MAX_HANDOVERS_PER_ROBOT = 3


def _per_zone(fleet: Mapping[str, BeliefSequencer], chances: Mapping[str, float]) -> dict[str, float]:
    """The chance per zone (robots sharing a zone count once)."""
    out: dict[str, float] = {}
    for r, p in chances.items():
        key = ",".join(sorted(fleet[r].view.map.rooms))
        out[key] = max(out.get(key, 0.0), p)
    return out


@dataclass(frozen=True)
class Move:
    """A subtask moved from one robot to another, and why."""

    subtask: Subtask
    from_robot: str
    to: str
    reason: str


@dataclass
class Adaptation:
    """Run-time re-planning over the fleet's adaptive sequencers."""

    ctx: PlanningContext
    model: CostModel = field(default_factory=CostModel)
    min_success: float = 0.3
    board: Board = field(default_factory=Board)
    fleet: dict[str, BeliefSequencer] = field(default_factory=dict)
    tried: dict[str, set[str]] = field(default_factory=dict)
    halted: set[str] = field(default_factory=set)
    visits: dict[tuple[str, str], Counter[str]] = field(default_factory=dict)
    handovers: dict[str, int] = field(default_factory=dict)
    _moves: list[Move] = field(default_factory=list)

    def attach(self, sequencers: Mapping[str, Sequencer]) -> None:
        """Wire the adaptive sequencers to this run (others are left as they are)."""
        for robot, seq in sequencers.items():
            if isinstance(seq, BeliefSequencer):
                seq.board, seq.handover = self.board, self.hand_over
                self.fleet[robot] = seq
            elif isinstance(seq, ScoutSequencer):
                seq.board, seq.sighted = self.board, self.sighted

    def robot_halted(self, robot: str) -> None:
        self.halted.add(robot)

    def take_moves(self) -> list[Move]:
        out, self._moves = self._moves, []
        return out

    def hand_over(self, robot: str, st: Subtask, searched: list[str], strict: bool) -> str | None:
        """Move ``st`` to the robot now most likely to find it, every search so far counted as a
        miss: with ``strict``, an untried robot with at least ``min_success``; else (its robot
        searched everywhere) the likeliest other robot whose zone holds at least half the average
        chance left per zone. None: the subtask stays (and may end not found)."""
        self.visits[(st.id, robot)] = Counter(searched)
        self.tried.setdefault(st.id, set()).add(robot)
        self.handovers[st.id] = self.handovers.get(st.id, 0) + 1
        if self.handovers[st.id] > MAX_HANDOVERS_PER_ROBOT * len(self.fleet):
            return None
        misses = self.misses(st.id)
        chances = {r: self._chance(seq, st.object, misses) for r, seq in self._open_robots(set()).items()}
        if strict:
            pool = {r: p for r, p in chances.items()
                    if r not in self.tried[st.id] and p >= self.min_success}
        else:
            zones = _per_zone(self.fleet, chances)
            fair = FAIR_SHARE * sum(zones.values()) / max(len(zones), 1)
            pool = {r: p for r, p in chances.items() if r != robot and p > 1e-4 and p >= fair}
        if not pool:
            return None
        best = max(sorted(pool), key=lambda r: pool[r])
        self.fleet[best].misses[st.object] = misses
        return self._move(st, robot, best, f"not found in {robot}'s {'likely ' if strict else ''}"
                                           f"places; {best} finds it with probability "
                                           f"{pool[best]:.2f}")

    def misses(self, subtask: str) -> Counter[str]:
        """Every robot's fruitless visits per place for ``subtask``."""
        out: Counter[str] = Counter()
        for (sid, _), seen in self.visits.items():
            if sid == subtask:
                out.update(seen)
        return out

    def _chance(self, seq: BeliefSequencer, obj: str, misses: Counter[str]) -> float:
        belief = seq.belief_of(obj)
        for place, n in misses.items():
            for _ in range(n):
                belief.missed(place, self.model.miss_rate)
        return estimate(seq.view, obj, self.model, here=seq.here, belief=belief.places,
                        prior=1.0).success

    def sighted(self, scout: str, st: Subtask, place: str) -> None:
        """A scout saw ``st``'s object at ``place``: the cheapest capable robot fetches it."""
        holder = next((r for r, s in self.fleet.items() if st in s.waiting() or (
            s.unfinished() and s.unfinished()[0].id == st.id)), None)
        costs = {r: self._finish(r) + self._cost(r, st.object, place) for r, s in
                 self._open_robots(set()).items() if s.view.map.has(place)}
        if not costs:
            return
        best = min(costs, key=lambda r: (costs[r], r))
        if holder is not None and (best == holder or self.fleet[holder].withdraw(st.id) is None):
            self.fleet[holder].tell(st.object, place)
            return
        self._move(st, holder or scout, best, f"{scout} saw it in the {place}")

    def when_idle(self, robot: str, now: float, free_at: Mapping[str, float]) -> bool:
        """An idle robot takes the last queued subtask of the busiest robot, if that is sooner."""
        me = self.fleet.get(robot)
        if me is None or robot in self.halted:
            return False
        ends = {r: max(free_at.get(r, 0.0), now) + self._finish(r)
                for r, s in self.fleet.items() if r != robot and s.waiting()}
        for busy in sorted(ends, key=lambda r: -ends[r]):
            st = self.fleet[busy].waiting()[-1]
            if robot in self.tried.get(st.id, set()):
                continue  # it searched in vain for this one already
            mine = estimate(me.view, st.object, self.model, here=me.here)
            if mine.success >= self.min_success and now + mine.cost < ends[busy] and \
                    self.fleet[busy].withdraw(st.id) is not None:
                self._move(st, busy, robot, f"{robot} was idle and finishes it sooner "
                                            f"({now + mine.cost:.0f} s < {ends[busy]:.0f} s)")
                return True
        return False

    def _open_robots(self, tried: set[str]) -> dict[str, BeliefSequencer]:
        return {r: s for r, s in self.fleet.items() if r not in tried and r not in self.halted}

    def _finish(self, robot: str) -> float:
        """Expected seconds the robot still needs for its current and queued subtasks."""
        seq = self.fleet[robot]
        return sum(estimate(seq.view, st.object, self.model).cost for st in seq.unfinished())

    def _cost(self, robot: str, obj: str, place: str) -> float:
        seq = self.fleet[robot]
        return estimate(seq.view, obj, self.model, here=seq.here, prior=1.0,
                        belief={place: 1.0}).cost

    def _move(self, st: Subtask, src: str, dst: str, reason: str) -> str:
        self.fleet[dst].add(st)
        self._moves.append(Move(st, src, dst, reason))
        return dst

