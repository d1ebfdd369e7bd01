"""Plans that adapt during execution: hand-over, work taken by idle robots, scouts' sightings.

The executor calls ``attach`` once with the run's sequencers, ``when_idle`` when a robot has
nothing left, and drains ``take_moves`` after every step to trace each move and wake its
receiver. Every decision uses the robots' own knowledge through ``onsite.planning.cost``.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field

from onsite.core.skills import Skill
from onsite.core.tasks import Sequencer, Subtask
from onsite.planning.belief_scout import ScoutSequencer
from onsite.planning.belief_sequencer import Board, FleetSequencer
from onsite.planning.cost import CostModel, estimate
from onsite.planning.sequence import GroundedSequencer
from onsite.planning.view import PlanningContext, RobotView

LAST_CHANCE = 0.02  # below this, a subtask whose robot searched everything ends not found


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
    fleet: dict[str, FleetSequencer] = field(default_factory=dict)
    tried: dict[str, set[str]] = field(default_factory=dict)
    halted: set[str] = field(default_factory=set)
    searched: dict[str, set[str]] = field(default_factory=dict)
    _moves: list[Move] = field(default_factory=list)

    def attach(self, sequencers: Mapping[str, Sequencer]) -> None:
        """Wire the adaptive sequencers to this run (others are left as they are)."""
        for robot, seq in sequencers.items():
            if isinstance(seq, FleetSequencer):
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
        """Move ``st`` to the untried robot now most likely to find it, given where it was not
        found; ``strict`` asks for at least ``min_success``, else any chance above ``LAST_CHANCE``."""
        self.searched.setdefault(st.id, set()).update(searched)
        tried = self.tried.setdefault(st.id, set()) | {robot}
        self.tried[st.id] = tried
        best, p_best = None, self.min_success if strict else LAST_CHANCE
        for other, seq in sorted(self._open_robots(tried).items()):
            belief = seq.belief_of(st.object)
            for place in self.searched[st.id]:
                belief.missed(place, self.model.miss_rate)
            p = estimate(seq.view, st.object, self.model, here=seq.here, belief=belief.places,
                         prior=1.0).success
            if p >= p_best and (best is None or p > p_best):
                best, p_best = other, p
        if best is None:
            return None
        return self._move(st, robot, best, f"not found in {robot}'s {'likely ' if strict else ''}"
                                           f"places; {best} finds it with probability {p_best:.2f}")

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

    def _open_robots(self, tried: set[str]) -> dict[str, FleetSequencer]:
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


def adaptive_sequencer(seq: Sequencer, view: RobotView) -> Sequencer:
    """The adaptive form of a grounded sequencer: a scout's or a capable robot's (others kept)."""
    if not isinstance(seq, GroundedSequencer):
        return seq
    if view.can_retrieve:
        return FleetSequencer(view)
    if {Skill.NAVIGATION, Skill.OBJECT_DETECTION} <= view.skills:
        return ScoutSequencer(view)
    return seq
