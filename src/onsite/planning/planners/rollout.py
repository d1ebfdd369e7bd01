"""Imagined runs: a plan executed by the planner's own sequencers in worlds drawn from the
robots' knowledge, to price what execution does.

A world places each wanted object in one room, drawn from the fleet's belief (every robot's
knowledge fused: ``onsite.planning.allocate.cost.fleet_belief``). Skills take
the cost model's nominal durations, travel is door-graph metres at each robot's speed, and a
skill fails with the rate the robot reports (else the model's default). The run itself is the
executor's in simulated time: one robot acts at a time in time order, an idle robot asks the
run's adapter for work, and a move wakes its receiver; so the search order, capacity, doors and
zones, speeds, hand-overs and retries after failures are priced as they will happen.
"""

from __future__ import annotations

import heapq
from collections.abc import Callable, Mapping
from dataclasses import dataclass, field

import numpy as np

from onsite.context import PlanningContext, RobotView
from onsite.core.skills import Outcome, OutcomeKind, Skill, SkillCall
from onsite.core.tasks import Sequencer, Subtask
from onsite.planning.adapt.adaptation import Adaptation
from onsite.planning.allocate.cost import CostModel, distance, fleet_belief
from onsite.planning.types import Allocation

MAX_STEPS = 200  # per robot, as the executor's
UNDELIVERED = 1_000.0  # seconds an object not delivered adds to an imagined run's score

World = dict[str, str]  # object -> the room it is in
Execute = Callable[[Allocation], tuple[dict[str, Sequencer], Adaptation | None]]


def sample_worlds(objects: list[str], ctx: PlanningContext, model: CostModel, n: int,
                  seed: int) -> list[World]:
    """``n`` worlds, each object in a room drawn from the fleet's belief."""
    rng = np.random.default_rng([seed, 29])
    beliefs = {o: fleet_belief(o, ctx, model) for o in dict.fromkeys(objects)}
    worlds: list[World] = []
    for _ in range(n):
        world: World = {}
        for o, b in beliefs.items():
            if b:
                rooms, ps = list(b), np.array(list(b.values()))
                world[o] = rooms[int(rng.choice(len(rooms), p=ps / ps.sum()))]
        worlds.append(world)
    return worlds


@dataclass
class ImaginedRobot:
    """A robot of an imagined world: the simulator's rules from the robot's own view."""

    view: RobotView
    world: World
    rng: np.random.Generator
    model: CostModel
    delivered: list[str]
    room: str = ""
    held: list[str] = field(default_factory=list)
    detected: set[str] = field(default_factory=set)

    def __post_init__(self) -> None:
        self.room = self.room or self.view.start

    def act(self, call: SkillCall) -> Outcome:
        if call.skill not in self.view.skills:
            return Outcome.failure(f"{call.skill.value} is not a skill", kind=OutcomeKind.REFUSED)
        handler = {Skill.NAVIGATION: self._navigate, Skill.OBJECT_DETECTION: self._detect,
                   Skill.PICK: self._pick, Skill.PLACE: self._place}[call.skill]
        return handler(call.argument)

    def _lucky(self, skill: Skill) -> bool:
        return bool(self.rng.random() >= self.model.rate(self.view, skill))

    def _navigate(self, place: str) -> Outcome:
        base = self.model.seconds(Skill.NAVIGATION)
        if not self.view.map.has(place):
            return Outcome.failure("unreachable", duration=base)
        travel = base + distance(self.view, self.room, place) / self.model.speed_of(self.view)
        if not self._lucky(Skill.NAVIGATION):
            return Outcome.failure("navigation failed", duration=travel / 2)
        self.room, self.detected = place, set()
        return Outcome.success(duration=travel)

    def _detect(self, obj: str) -> Outcome:
        duration = self.model.seconds(Skill.OBJECT_DETECTION)
        if self.world.get(obj) != self.room or not self._lucky(Skill.OBJECT_DETECTION):
            return Outcome.failure("not detected", duration=duration)
        self.detected.add(obj)
        return Outcome.success(duration=duration)

    def _pick(self, obj: str) -> Outcome:
        if len(self.held) >= max(self.view.capacity, 1):
            return Outcome.failure("hands full", kind=OutcomeKind.HANDS_FULL)
        if obj not in self.detected or self.world.get(obj) != self.room:
            return Outcome.failure("not detected here")
        if not self._lucky(Skill.PICK):
            return Outcome.failure("grasp failed", duration=self.model.seconds(Skill.PICK))
        self.held.append(obj)
        self.world[obj] = ""
        return Outcome.success(duration=self.model.seconds(Skill.PICK))

    def _place(self, place: str) -> Outcome:
        if not self.held or place != self.room:
            return Outcome.failure("cannot place")
        if not self._lucky(Skill.PLACE):
            return Outcome.failure("place failed", duration=self.model.seconds(Skill.PLACE))
        obj = self.held.pop(0)
        self.world[obj] = self.room
        if self.room == self.view.gather:
            self.delivered.append(obj)
        return Outcome.success(duration=self.model.seconds(Skill.PLACE))


@dataclass
class _Loop:
    """The executor's simulated-time loop over imagined robots."""

    sequencers: Mapping[str, Sequencer]
    robots: Mapping[str, ImaginedRobot]
    adapter: Adaptation | None
    heap: list[tuple[float, int, str]] = field(default_factory=list)
    free_at: dict[str, float] = field(default_factory=dict)
    parked: set[str] = field(default_factory=set)
    steps: dict[str, int] = field(default_factory=dict)

    def run(self) -> float:
        """The makespan: the last step's end."""
        order = {r: i for i, r in enumerate(self.sequencers)}
        self.heap = [(0.0, i, r) for r, i in order.items()]
        if self.adapter is not None:
            self.adapter.attach(self.sequencers)
        end = 0.0
        while self.heap:
            at, i, robot = heapq.heappop(self.heap)
            after = self._turn(robot, at, order)
            if after is not None:
                end = max(end, after)
                heapq.heappush(self.heap, (after, i, robot))
        return end

    def _turn(self, robot: str, now: float, order: Mapping[str, int]) -> float | None:
        """One turn: a step (its end), work taken (now) or parked (None)."""
        call = self.sequencers[robot].next_call()
        if call is None or self.steps.get(robot, 0) >= MAX_STEPS:
            if call is None and self.adapter is not None and \
                    self.adapter.when_idle(robot, now, self.free_at):
                self._moves(now, order)
                return now
            self.parked.add(robot)
            return None
        outcome = self.robots[robot].act(call)
        self.steps[robot] = self.steps.get(robot, 0) + 1
        end = now + max(outcome.duration, 0.0)
        self.sequencers[robot].observe(call, outcome)
        self.free_at[robot] = end
        self._moves(end, order)
        return end

    def _moves(self, when: float, order: Mapping[str, int]) -> None:
        if self.adapter is None:
            return
        for m in self.adapter.take_moves():
            if m.to in self.parked:
                self.parked.discard(m.to)
                heapq.heappush(self.heap, (max(self.free_at.get(m.to, 0.0), when), order[m.to], m.to))


def imagined_run(execute: Execute, allocation: Allocation, subtasks: list[Subtask],
                 ctx: PlanningContext, model: CostModel, world: World, seed: int) -> float:
    """One imagined run of ``allocation`` in ``world``: its makespan plus ``UNDELIVERED``
    seconds per wanted object not delivered."""
    sequencers, adapter = execute(allocation)
    here, delivered = dict(world), list[str]()
    robots = {r: ImaginedRobot(v, here, np.random.default_rng([seed, i]), model, delivered)
              for i, (r, v) in enumerate(ctx.robots.items()) if r in sequencers}
    makespan = _Loop(sequencers, robots, adapter).run()
    missing = len({st.object for st in subtasks} - set(delivered))
    return makespan + UNDELIVERED * missing


def expected_run(execute: Execute, allocation: Allocation, subtasks: list[Subtask],
                 ctx: PlanningContext, model: CostModel, worlds: list[World], seed: int) -> float:
    """The mean score of ``allocation`` over ``worlds`` (the same worlds and luck for every
    allocation compared, so that differences are the plans')."""
    scores = [imagined_run(execute, allocation, subtasks, ctx, model, w, seed + 1000 * k)
              for k, w in enumerate(worlds)]
    return float(np.mean(scores)) if scores else 0.0
