"""Expected cost of a retrieval subtask for one robot, from that robot's own knowledge.

Search goes over the robot's places in its search order; each visit costs travel (door-graph
metres at the robot's speed, plus the navigation overhead) and one detection, and happens only
if the object was not found earlier, so it is weighted by P(not found yet). A found object adds
pick, the trip to the gather room and place. An object the robot has never seen gets a low
probability of being in its zone, spread evenly over its rooms: a low success probability, not
a zero cost. Capacity k shares one return trip among k objects.

The success probability is the chance the object is in the places the robot will search (how
sure its knowledge is that the object is in its zone at all, times the presence table summed
over those places) times the chance its skills succeed within their retries (the failure rates
the robot reports, else ``CostModel.failure``).

Expected seconds come in two pricings. The planners rank robots with the nominal one (a look
misses with ``miss_rate``, every skill is tried once). ``CostModel(reported=True)`` prices what
the robot reports: a look misses when detection fails all its tries, and each skill takes its
expected tries, ``sum_{k<n} f^k`` for failure rate f and n tries (what calibration compares with
the runs). Robots report their speed (used in both) but not their skill durations, so both use
``CostModel.durations``.
"""

from __future__ import annotations

import math
import re
from collections.abc import Mapping
from dataclasses import dataclass, field, replace

from onsite.context import PlanningContext, RobotView
from onsite.core.skills import Skill
from onsite.planning.search import search_order
from onsite.planning.types import Allocation, Assignment

NOMINAL_SPEED = 0.5


@dataclass(frozen=True)
class CostModel:
    """Nominal skill durations (s), speed (m/s) and detector figures the planner assumes; the
    skills' default failure rates and how often its sequencer tries each (the grounded
    sequencer's retries plus one, by default)."""

    durations: dict[Skill, float] = field(default_factory=lambda: {
        Skill.NAVIGATION: 2.0, Skill.OBJECT_DETECTION: 3.0, Skill.PICK: 8.0, Skill.PLACE: 5.0})
    speed: float = NOMINAL_SPEED
    miss_rate: float = 0.2
    seen_prior: float = 0.95
    unseen_prior: float = 0.1
    failure: dict[Skill, float] = field(default_factory=lambda: {
        Skill.NAVIGATION: 0.05, Skill.OBJECT_DETECTION: 0.1, Skill.PICK: 0.1, Skill.PLACE: 0.05})
    tries: dict[Skill, int] = field(default_factory=lambda: {
        Skill.NAVIGATION: 3, Skill.OBJECT_DETECTION: 2, Skill.PICK: 3, Skill.PLACE: 3})
    reported: bool = False

    def seconds(self, skill: Skill) -> float:
        return self.durations.get(skill, 0.0)

    def priced(self, view: RobotView, skill: Skill) -> float:
        """Expected seconds of one call of ``skill``: its duration times its calls."""
        return self.seconds(skill) * self.calls(view, skill)

    def calls(self, view: RobotView, skill: Skill) -> float:
        """How many calls one step of ``skill`` takes: its expected tries when pricing what the
        robot reports, else one."""
        if not self.reported:
            return 1.0
        return expected_tries(self.rate(view, skill), self.tries.get(skill, 1))

    def detects(self, view: RobotView) -> float:
        """P(a look at the object's place finds it): nominal ``1 - miss_rate``, or from the robot's
        reported detection failure rate within its tries."""
        return self.works(view, Skill.OBJECT_DETECTION) if self.reported else 1.0 - self.miss_rate

    def rate(self, view: RobotView, skill: Skill) -> float:
        """The skill's failure rate: the robot's, else the default."""
        rates = view.failure if view.failure is not None else self.failure
        return rates.get(skill, 0.0)

    def for_robot(self, view: RobotView, floor: float = 0.01) -> CostModel:
        """This model with the robot's own miss rate per look: the detection failure rate it
        reports (at least ``floor``), else the nominal one."""
        if view.failure is None or Skill.OBJECT_DETECTION not in view.failure:
            return self
        return replace(self, miss_rate=max(view.failure[Skill.OBJECT_DETECTION], floor))

    def speed_of(self, view: RobotView) -> float:
        return view.speed or self.speed

    def works(self, view: RobotView, skill: Skill) -> float:
        """P(the skill succeeds within its tries): the robot's failure rate, else the default."""
        return 1.0 - self.rate(view, skill) ** self.tries.get(skill, 1)


def expected_tries(failure: float, tries: int) -> float:
    """Expected calls of a skill that fails with ``failure`` and is tried up to ``tries`` times:
    the k-th call happens when the k-1 before it failed, so ``sum_{k<n} f^k``."""
    return float(sum(failure ** k for k in range(max(tries, 1))))


@dataclass(frozen=True)
class Estimate:
    """Expected seconds, success probability and expected travel (m) of one robot doing one subtask."""

    robot: str
    cost: float
    success: float
    travel: float


def presence(view: RobotView, obj: str, model: CostModel) -> tuple[float, dict[str, float]]:
    """P(object in this robot's zone) and P(place | object) over the places it would search."""
    ranked = dict(view.knowledge.ranked_places(obj))
    if ranked:
        return model.seen_prior, ranked
    rooms = list(dict.fromkeys([*view.places, *view.map.rooms]))
    return model.unseen_prior, {r: 1.0 / len(rooms) for r in rooms} if rooms else {}


_FLEET: dict[tuple[int, int, str], tuple[PlanningContext, CostModel, dict[str, float]]] = {}
_Key = tuple[int, int, str, str | None, tuple[str, ...] | None, float | None,
             tuple[tuple[str, float], ...] | None]
_MEMO: dict[_Key, tuple[RobotView, CostModel, Estimate]] = {}
MEMO_SIZE = 200_000
"""Estimates remembered (a re-planning run asks for the same ones again and again)."""


FLOOR = 1e-3  # a room a robot's knowledge leaves out keeps a little of its mass


def fleet_belief(obj: str, ctx: PlanningContext, model: CostModel) -> dict[str, float]:
    """P(room) for ``obj`` over every room some robot can search, from all robots' knowledge
    fused by Bayes' rule: each robot's P(in my zone) spread by its P(place | object), the rest
    spread evenly over the rooms outside its zone; robots' beliefs multiplied, as independent
    evidence (remembered per context, model and object)."""
    key = (id(ctx), id(model), obj)
    hit = _FLEET.get(key)
    if hit is not None and hit[0] is ctx and hit[1] is model:
        return hit[2]
    views = [v for v in ctx.robots.values() if v.map.rooms]
    rooms = list(dict.fromkeys(r for v in views for r in v.map.rooms))
    logp = dict.fromkeys(rooms, 0.0)
    for v in views:
        for room, p in _opinion(v, obj, model, rooms).items():
            logp[room] += math.log(max(p, 1e-12))
    top = max(logp.values(), default=0.0)
    weights = {r: math.exp(x - top) for r, x in logp.items()}
    total = sum(weights.values())
    out = {r: w / total for r, w in weights.items()} if total > 0 else {}
    if len(_FLEET) >= MEMO_SIZE:
        _FLEET.clear()
    _FLEET[key] = (ctx, model, out)
    return out


def _opinion(view: RobotView, obj: str, model: CostModel, rooms: list[str]) -> dict[str, float]:
    """One robot's P(room) over ``rooms``: its zone by its knowledge, the rest evenly."""
    mine = set(view.map.rooms)
    inside = certainty(view, obj, model)
    _, p_place = presence(view, obj, model)
    total = sum(p_place.get(r, 0.0) for r in mine) or 1.0
    out = {r: inside * (p_place.get(r, 0.0) / total + FLOOR) for r in mine}
    outside = [r for r in rooms if r not in mine]
    for r in outside:
        out[r] = (1.0 - inside) / len(outside)
    return out


def in_zone(view: RobotView, belief: Mapping[str, float]) -> tuple[float, dict[str, float]]:
    """The fleet's belief seen by one robot: P(in its zone), and P(place | in its zone)."""
    mass = {r: belief.get(r, 0.0) for r in view.map.rooms}
    total = sum(mass.values())
    if total <= 0:
        return 0.0, {}
    return min(total, 1.0), {r: p / total for r, p in mass.items()}


def distance(view: RobotView, a: str, b: str) -> float:
    """Door-graph metres between two places of the robot; a place off its map counts as far."""
    d = view.map.distance(a, b)
    if math.isfinite(d):
        return d
    return 0.0 if a == b else _far(view)


def _far(view: RobotView) -> float:
    rooms = view.map.rooms
    ds = [view.map.distance(a, b) for a in rooms for b in rooms]
    finite = [d for d in ds if math.isfinite(d)]
    return max(finite, default=10.0)


def estimate(view: RobotView, obj: str, model: CostModel, here: str | None = None,
             order: list[str] | None = None, prior: float | None = None,
             belief: dict[str, float] | None = None) -> Estimate:
    """Expected cost of retrieving ``obj`` starting at ``here`` (default: the gather room);
    remembered per view, model and arguments (the entry holds the view and model, so neither
    id is reused while it is kept)."""
    key: _Key = (id(view), id(model), obj, here, None if order is None else tuple(order), prior,
                 None if belief is None else tuple(belief.items()))
    hit = _MEMO.get(key)
    if hit is not None and hit[0] is view and hit[1] is model:
        return hit[2]
    out = _estimate(view, obj, model, here, order, prior, belief)
    if len(_MEMO) >= MEMO_SIZE:
        _MEMO.clear()
    _MEMO[key] = (view, model, out)
    return out


def _estimate(view: RobotView, obj: str, model: CostModel, here: str | None,
              order: list[str] | None, prior: float | None,
              belief: dict[str, float] | None) -> Estimate:
    here = here or view.gather
    p_zone, p_place = presence(view, obj, model)
    if prior is not None:
        p_zone = prior
    if belief is not None:
        p_place = belief
    order = order or [p for p in search_order(view, obj, here) if p in p_place]
    speed, detect = model.speed_of(view), model.detects(view)
    nav, look = model.priced(view, Skill.NAVIGATION), model.priced(view, Skill.OBJECT_DETECTION)
    finish = model.priced(view, Skill.PICK) + nav + model.priced(view, Skill.PLACE)
    back_share, moves = 1.0 / max(view.capacity, 1), model.calls(view, Skill.NAVIGATION)
    cost = travel = 0.0
    reach, where = 1.0, here
    for place in order:
        leg = distance(view, where, place)
        cost += reach * (nav + leg / speed * moves + look)
        travel += reach * leg
        found = p_zone * p_place.get(place, 0.0) * detect
        home = distance(view, place, view.gather)
        cost += found * (finish + back_share * home / speed * moves)
        travel += found * back_share * home
        reach, where = max(reach - found, 0.0), place
    p_in = certainty(view, obj, model) if prior is None else prior
    success = p_in * sum(p_place.get(p, 0.0) for p in order) * reliability(view, model)
    return Estimate(view.id, round(cost, 3), round(min(success, 1.0), 4), round(travel, 3))


def certainty(view: RobotView, obj: str, model: CostModel) -> float:
    """P(object in this robot's zone) from its knowledge.

    Seen: each session that reported it is independent evidence, wrong with ``1 - seen_prior``
    (sessions = its ``marginal`` times the robot's observation count, when known). Unseen:
    ``unseen_prior`` updated by every look at its rooms that missed it (``miss_rate`` each).
    """
    count = view.knowledge.source.get("observations")
    sessions = float(count) if isinstance(count, int) and count > 0 else None
    row = view.knowledge.objects.get(obj)
    if row is not None:
        reports = max(row.marginal * sessions, 1.0) if sessions else 1.0
        return float(1.0 - (1.0 - model.seen_prior) ** reports)
    if sessions is None:
        return model.unseen_prior
    looks = sessions / max(len(view.places), 1)
    there = model.unseen_prior * float(model.miss_rate ** looks)
    return there / (there + 1.0 - model.unseen_prior)


def reliability(view: RobotView, model: CostModel) -> float:
    """P(a present object is found, picked and placed): finding it at its place (navigation and
    detection), then pick, the way back and place, each within its tries."""
    nav = model.works(view, Skill.NAVIGATION)
    return (nav * model.works(view, Skill.OBJECT_DETECTION) * model.works(view, Skill.PICK)
            * nav * model.works(view, Skill.PLACE))


def start_offset(view: RobotView, model: CostModel) -> float:
    """Seconds from the robot's start to its gather room (estimates assume it starts there)."""
    return distance(view, view.start, view.gather) / model.speed_of(view)


_SECONDS = re.compile(r"\b(\d+(?:\.\d+)?) s\b")
"""Seconds as a planner's reason quotes them ("expected makespan minimised: 58 s ...")."""


def in_run_clock(alloc: Allocation, scale: Mapping[str, float]) -> Allocation:
    """The allocation with each expected cost, and the seconds its reason quotes, in the run's
    clock: the robot's simulated seconds times its time ``scale`` (wall seconds per simulated
    second; robots not named keep theirs)."""
    def clocked(a: Assignment, x: float) -> Assignment:
        cost = None if a.expected_cost is None else round(a.expected_cost * x, 3)
        reason = _SECONDS.sub(lambda m: f"{float(m.group(1)) * x:.3g} s", a.reason)
        return a.model_copy(update={"expected_cost": cost, "reason": reason})

    return {sid: clocked(a, scale[a.robot]) if a.robot in scale and scale[a.robot] != 1.0 else a
            for sid, a in alloc.items()}
