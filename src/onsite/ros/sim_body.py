"""What the simulated ROS 1 and ROS 2 robots share: the simulator's robot behind a lock, its
pose as it drives, the goals in progress (a stop waits for their abort), what it sees."""

from __future__ import annotations

import threading
from abc import ABC, abstractmethod
from collections.abc import Iterator
from contextlib import contextmanager
from typing import Any

from onsite.core.skills import Outcome, Pose, Skill, SkillCall
from onsite.ros.places import room_at, room_pose
from onsite.ros.sim_config import namespace
from onsite.scenario import Scenario
from onsite.sim.household import SimulatedHousehold


class SimBody(ABC):
    """One simulated robot's state under ``/<robot>`` (its ROS side is the subclass's)."""

    def __init__(self, sc: Scenario, robot: str, time_scale: float = 1.0, seed: int = 0):
        self.sc, self.robot, self.time_scale = sc, robot, time_scale
        self.sim = SimulatedHousehold(sc, seed=seed).robot(robot)
        self.ns = namespace(robot)
        self.pose = room_pose(sc.rooms[self.sim.room])
        self.driving = False
        zone = sc.zone_of(robot).rooms  # its own floor first: floors share coordinates
        self._rooms = [*zone, *(r for r in sc.rooms if r not in zone)]
        self._lock = threading.Lock()
        self._keep: list[Any] = []
        self.stopping = threading.Event()
        """Set when the node is about to shut down: every goal in progress is aborted first."""
        self._goals = threading.Condition()
        self._active = 0

    def _act(self, call: SkillCall) -> Outcome:
        """The simulated skill. A place the simulator has no room of (the caller's own word for
        it, as a robot taught by voice names its places) is where the robot stands: a robot
        puts an object down where it is, whatever its caller calls the place."""
        with self._lock:
            if call.skill is Skill.PLACE and call.argument not in self.sc.site.rooms:
                call = call.model_copy(update={"argument": self.sim.room})
            return self.sim.act(call)

    @contextmanager
    def _goal(self) -> Iterator[None]:
        """A goal in progress, counted so that a stop waits for it to be aborted."""
        with self._goals:
            self._active += 1
        try:
            yield
        finally:
            with self._goals:
                self._active -= 1
                self._goals.notify_all()

    def _wait_goals_ended(self, timeout: float) -> None:
        """Say the node is stopping, and wait up to ``timeout`` s for its goals to end."""
        self.stopping.set()
        with self._goals:
            self._goals.wait_for(lambda: self._active == 0, timeout=timeout)

    def _set_out(self, target: Pose) -> tuple[Outcome, tuple[str, set[str]]]:
        """The simulated drive to ``target``'s room (decided now), and the state to restore
        when the goal is cancelled before it arrives."""
        room = room_at(self.sc.site, self._rooms, target.x, target.y)
        with self._lock:
            before = (self.sim.room, set(self.sim.detected))
            outcome = self.sim.act(SkillCall(skill=Skill.NAVIGATION,
                                             argument=room or f"({target.x:g}, {target.y:g})"))
        return outcome, before

    def _turn_back(self, before: tuple[str, set[str]]) -> None:
        """Undo a drive that was cancelled: the robot is where it was, seeing what it saw."""
        with self._lock:
            self.sim.room, self.sim.detected = before

    def _move(self, start: Pose, target: Pose, done: float) -> None:
        """Be ``done`` (0..1) of the way from ``start`` to ``target``, and say so on amcl_pose."""
        self.pose = Pose(x=start.x + (target.x - start.x) * done,
                         y=start.y + (target.y - start.y) * done, yaw=target.yaw)
        self._publish_pose()

    @abstractmethod
    def _publish_pose(self) -> None:
        """Publish ``self.pose`` on the robot's ``amcl_pose``."""

    def _seen(self) -> list[str]:
        """The objects in the robot's room (none while driving); they count as detected."""
        with self._lock:
            room = self.sim.room
            seen = [] if self.driving else sorted(
                o for o, where in self.sim.world.location.items() if where == room)
            self.sim.detected.update(seen)
        return seen

    def _detection_period(self, tick: float) -> float:
        """Wall seconds between detections messages: the detection time, at least ``tick``."""
        return max(self.sc.simulator.durations.get(Skill.OBJECT_DETECTION, 0.0) * self.time_scale, tick)
