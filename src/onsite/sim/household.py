"""The simulated household: where every object is, and one backend per robot.

Simulated time: a skill returns its duration instead of sleeping, so a whole run takes
milliseconds. Failures are seeded per robot, so one robot's luck does not depend on another's.
``SimulatedRobot.act`` is the synchronous simulation step; ``execute`` is the async backend call.
"""

from __future__ import annotations

import numpy as np

from onsite.core.numbers import MAX_DURATION
from onsite.core.skills import Outcome, OutcomeKind, Pose, Skill, SkillCall
from onsite.execution.backend import RobotBackend
from onsite.maps import ZoneMap
from onsite.scenario import Scenario
from onsite.sim.faults import Fault


class SimulatedHousehold:
    """Ground truth at run time: object locations (a room, or carried by a robot)."""

    def __init__(self, scenario: Scenario, seed: int = 0, faults: list[Fault] | None = None):
        self.scenario = scenario
        self.seed = seed
        self.faults = list(faults or [])
        self.location: dict[str, str] = {o.id: o.room for o in scenario.objects.values()}
        self.delivered: list[str] = []

    def robot(self, robot_id: str) -> SimulatedRobot:
        """The backend of one robot (its own seeded random stream)."""
        index = list(self.scenario.robots).index(robot_id)
        faults = [f for f in self.faults if f.robot == robot_id]
        return SimulatedRobot(self, robot_id, np.random.default_rng([self.seed, index]), faults)

    def backends(self) -> dict[str, RobotBackend]:
        return {r: self.robot(r) for r in self.scenario.robots}

    def resolve_place(self, robot: str, place: str) -> str | None:
        """The room a place name refers to: a room id, else a room's unique place word."""
        zone_rooms = self.scenario.zone_of(robot).rooms
        if place in self.scenario.rooms:
            return place
        matches = [r for r in zone_rooms if place in self.scenario.rooms[r].words]
        return matches[0] if len(matches) == 1 else None


class SimulatedRobot(RobotBackend):
    """A simulated mobile manipulator confined to its zone.

    ``pose`` is where it stands on its map: its start room's pose, then after each navigation
    the call's target pose (else the reached room's). Travel times stay room to room.
    """

    def __init__(self, world: SimulatedHousehold, robot: str, rng: np.random.Generator,
                 faults: list[Fault]):
        self.world, self.robot, self.rng, self.faults = world, robot, rng, faults
        spec = world.scenario.robots[robot]
        self.room = spec.start
        self.map = ZoneMap.for_robot(world.scenario.site, robot)
        self.pose: Pose = world.scenario.rooms[spec.start].navigation_pose
        self.settings = world.scenario.simulator
        self.speed = spec.speed or self.settings.speed
        self.capacity = spec.capacity
        self.held: list[str] = []
        self.detected: set[str] = set()
        self.calls = 0
        self.picks = 0
        self.halted = False

    async def execute(self, call: SkillCall) -> Outcome:
        return self.act(call)

    def act(self, call: SkillCall) -> Outcome:
        """Simulate one skill call: its outcome and how long it took."""
        self.calls += 1
        if self.halted or self._fault_halts():
            self.halted = True
            return Outcome.failure("robot halted: emergency stop", halted=True)
        handler = {
            Skill.NAVIGATION: self._navigate,
            Skill.OBJECT_DETECTION: self._detect,
            Skill.PICK: self._pick,
            Skill.PLACE: self._place,
        }[call.skill]
        outcome = handler(call.argument)
        if call.skill is Skill.NAVIGATION and outcome.ok:
            self.pose = call.pose or self.world.scenario.rooms[self.room].navigation_pose
        return outcome

    @property
    def holding(self) -> str | None:
        """The first object held (the one ``place`` puts down next), or None."""
        return self.held[0] if self.held else None

    def _fault_halts(self) -> bool:
        for f in self.faults:
            if f.kind == "halt-after-pick" and self.picks >= 1:
                return True
            if f.kind == "halt-at-step" and self.calls >= f.step:
                return True
        return False

    def _duration(self, skill: Skill, extra: float = 0.0) -> float:
        return self.settings.durations.get(skill, 0.0) + extra

    def _lucky(self, skill: Skill) -> bool:
        return bool(self.rng.random() >= self.settings.failure_rate(skill))

    def _navigate(self, place: str) -> Outcome:
        base = self._duration(Skill.NAVIGATION)
        room = self.world.resolve_place(self.robot, place)
        if room is None:
            return Outcome.failure(f"unknown place {place}", duration=base)
        if not self.map.has(room):
            return Outcome.failure(f"unreachable: {room} is outside this robot's zone", duration=base)
        if any(f.kind == "block" and f.arg == room for f in self.faults):
            return Outcome.failure(f"unreachable: path to {room} is blocked", duration=base)
        distance = self.map.distance(self.room, room)
        if not np.isfinite(distance):
            return Outcome.failure(f"unreachable: no path to {room}", duration=base)
        travel = base + distance / self.speed
        if travel > MAX_DURATION:  # as a robot's navigation times out, at the longest timeout
            return Outcome.failure(f"navigation timed out: {distance:.6g} m to {room} at {self.speed:g} "
                                   f"m/s take {travel:.3g} s, more than a skill's {MAX_DURATION:,.0f} s",
                                   duration=MAX_DURATION, kind=OutcomeKind.TIMED_OUT)
        if not self._lucky(Skill.NAVIGATION):
            return Outcome.failure("navigation failed: path blocked", duration=travel / 2)
        self.room, self.detected = room, set()
        return Outcome.success(duration=travel)

    def _detect(self, obj: str) -> Outcome:
        duration = self._duration(Skill.OBJECT_DETECTION)
        if self.world.location.get(obj) != self.room or not self._lucky(Skill.OBJECT_DETECTION):
            return Outcome.failure("object not detected", duration=duration)
        self.detected.add(obj)
        return Outcome.success(duration=duration)

    def _pick(self, obj: str) -> Outcome:
        duration = self._duration(Skill.PICK)
        if len(self.held) >= (self.capacity or 1):
            return Outcome.failure(f"hands full: holding {', '.join(self.held)}", duration=0.0,
                                   kind=OutcomeKind.HANDS_FULL)
        if obj not in self.detected or self.world.location.get(obj) != self.room:
            return Outcome.failure("object not detected here", duration=0.0)
        if not self._lucky(Skill.PICK):
            return Outcome.failure("grasp failed", duration=duration)
        self.held.append(obj)
        self.picks += 1
        self.world.location[obj] = f"carried by {self.robot}"
        return Outcome.success(duration=duration)

    def _place(self, place: str) -> Outcome:
        duration = self._duration(Skill.PLACE)
        room = self.world.resolve_place(self.robot, place)
        if not self.held:
            return Outcome.failure("nothing to place", duration=0.0)
        if room != self.room:
            return Outcome.failure(f"not at {place}", duration=0.0)
        if not self._lucky(Skill.PLACE):
            return Outcome.failure("place failed", duration=duration)
        obj = self.held.pop(0)
        self.world.location[obj] = room
        if room == self.world.scenario.zone_of(self.robot).gather:
            self.world.delivered.append(obj)
        return Outcome.success(duration=duration)
