"""What a ROS 1 and a ROS 2 robot backend share: the body its calls tell, and one skill call
dispatched to navigation, the detections topic, an action or a service of the robot's config."""

from __future__ import annotations

import time
from abc import abstractmethod
from dataclasses import dataclass, field
from typing import Any

from onsite.core.skills import Outcome, Pose, Skill, SkillCall
from onsite.execution.backend import RobotBackend, Whereabouts
from onsite.ros.config import ActionInterface, RobotInterfaces, SkillInterface
from onsite.ros.detections import LatestLabels, SeenPose


def fill_pose(message: Any, name: str, seen: SeenPose, stamp: Any) -> None:
    """Set the ``geometry_msgs/PoseStamped`` field ``name`` of ``message`` to ``seen``."""
    target = getattr(message, name)
    target.header.frame_id, target.header.stamp = seen.frame, stamp
    position, orientation = target.pose.position, target.pose.orientation
    position.x, position.y, position.z = seen.position
    orientation.x, orientation.y, orientation.z, orientation.w = seen.orientation


@dataclass
class RosBody:
    """What the robot reports of itself: the place it last reached, what it holds, its pose."""

    room: str | None = None
    held: list[str] = field(default_factory=list)
    pose: Pose | None = None


class InterfacesBackend(RobotBackend):
    """A robot driven through the interfaces its config names (``config``); subclasses say how
    a goal, a service call and the liveness check go over their ROS."""

    config: RobotInterfaces
    _detections: LatestLabels | None = None
    _nav: Any = None
    """The navigation goals' client (its ``cancel()`` cancels the goal in progress)."""
    _actions: dict[Skill, Any]
    """Pick's and place's goal clients, where they are actions."""

    def __init__(self, robot: str, config: RobotInterfaces):
        self.robot, self.config, self.body = robot, config, RosBody()
        self.expected, self.capacity = dict(config.expected), config.capacity
        self.places = dict(config.places)
        self._seen_poses: dict[str, SeenPose] = {}
        """Where the detector last saw each object it was asked about (a Detection3D's pose)."""

    def object_pose(self, call: SkillCall,
                    spec: ActionInterface | SkillInterface) -> SeenPose | Outcome | None:
        """The pose to give a skill whose goal or request takes the object's (``spec.pose``):
        where it was detected; a failure when it was not; None when the skill takes none."""
        if not spec.pose:
            return None
        seen = self._seen_poses.get(call.argument)
        if seen is not None:
            return seen
        return Outcome.failure(f"{call.skill.value} {call.argument}: no pose of it was detected (its "
                               f"{call.skill.value} takes one: detect it first, on a Detection3DArray "
                               "topic)")

    def no_pose(self, call: SkillCall) -> Outcome | None:
        """The failure of a navigation to a place with no pose, else None."""
        if call.pose is not None or call.argument in self.config.places:
            return None
        return Outcome.failure(f"no pose for place {call.argument}: the robot's knowledge has "
                               "none and the ROS config's places do not name it")

    def whereabouts(self) -> Whereabouts:
        """The room it last drove to and what it picked, as its calls told."""
        return Whereabouts(self.body.room, tuple(self.body.held))

    async def execute(self, call: SkillCall) -> Outcome:
        """Run one skill on the robot; a dead ROS or navigation server is a halted robot."""
        halted = await self._halted()
        if halted is not None:
            return halted
        if call.skill is Skill.NAVIGATION:
            outcome = self.no_pose(call) or await self._navigate(call)
        elif call.skill is Skill.OBJECT_DETECTION and self._detections is not None:
            return await self._detect_on_topic(call)
        elif isinstance(spec := self.config.interface(call.skill), ActionInterface):
            outcome = await self._action(call, spec)
        else:
            outcome = await self._service(call, spec)
        self._note(call, outcome)
        return outcome

    async def cancel(self) -> None:
        """Cancel the goal in progress (its deadline passed or the coordinator cancelled it)."""
        for goals in (self._nav, *self._actions.values()):
            if goals is not None:
                goals.cancel()

    @abstractmethod
    async def _halted(self) -> Outcome | None:
        """A halted outcome when the robot's ROS or its navigation server is gone, else None."""

    @abstractmethod
    async def _navigate(self, call: SkillCall) -> Outcome:
        """Drive to the call's pose (else the config's pose for its place: there is one)."""

    @abstractmethod
    async def _action(self, call: SkillCall, spec: ActionInterface) -> Outcome:
        """Run the skill as the action ``spec`` names."""

    @abstractmethod
    async def _service(self, call: SkillCall, spec: SkillInterface) -> Outcome:
        """Run the skill as the service ``spec`` names."""

    async def _detect_on_topic(self, call: SkillCall) -> Outcome:
        """The first detections after the call: did they hold the label?"""
        assert self._detections is not None
        spec, started = self.config.detection, time.monotonic()
        labels = await self._detections.next_after(started, spec.timeout)
        if labels is None:
            halted = await self._halted()
            return halted or Outcome.failure(f"no detections on {self._detections.topic} within "
                                             f"{spec.timeout:g} s")
        took = time.monotonic() - started
        if call.argument in labels:
            seen = self._detections.poses.get(call.argument)
            if seen is not None:
                self._seen_poses[call.argument] = seen
            return Outcome.success(duration=took)
        return Outcome.failure("object not detected", duration=took)

    def _note(self, call: SkillCall, outcome: Outcome) -> None:
        """Keep the body's place and hands up to date after a skill that worked."""
        if not outcome.ok:
            return
        if call.skill is Skill.NAVIGATION:
            self.body.room = call.argument
        elif call.skill is Skill.PICK:
            self.body.held.append(call.argument)
        elif call.skill is Skill.PLACE and self.body.held:
            self.body.held.pop(0)
