"""``ros1``: a ROS 1 robot as an onsite robot backend, through its own interfaces.

Navigation sends a ``move_base`` goal at the call's pose (else the config's pose for the place);
detection, pick and place call the services (or await the detections topic) the config names.
While anything runs the master and the serving node are checked every ``liveness_period``: a
dead master or node halts the robot instead of hanging it. A deadline or cancel (the task is
cancelled, or ``cancel()``) preempts the goal with ``cancel_goal``.
"""

from __future__ import annotations

import asyncio
import logging
import time
from collections.abc import Awaitable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TypeVar

from onsite.core.skills import Outcome, Pose, Skill, SkillCall
from onsite.errors import UsageError
from onsite.execution.backend import RobotBackend
from onsite.ros.config import RosConfig, SkillInterface, load_ros_config
from onsite.ros.detections import DetectionsTopic
from onsite.ros.navigation import goal_outcome, move_base_goal, pose_of_message
from onsite.ros.runtime import init_node, master_alive, master_uri, node_alive, publisher_uri, ros_module

log = logging.getLogger(__name__)
T = TypeVar("T")


@dataclass
class RosBody:
    """What the robot reports of itself: the place it last reached, what it holds, its pose."""

    room: str | None = None
    held: list[str] = field(default_factory=list)
    pose: Pose | None = None


class Ros1Backend(RobotBackend):
    """Drives one ROS 1 robot; ``config`` is a ``RosConfig`` or its YAML file."""

    def __init__(self, robot: str, config: RosConfig | Path):
        self.robot = robot
        self.config = config if isinstance(config, RosConfig) else load_ros_config(config)
        self.body = RosBody()
        self.expected = dict(self.config.expected)
        self._client: Any = None
        self._server_uri: str | None = None
        self._detections: DetectionsTopic | None = None
        self._pose_sub: Any = None

    async def setup(self) -> None:
        """Start this process's node, then find the move_base action server and the services."""
        await asyncio.to_thread(init_node, f"onsite_{self.robot}")
        actionlib, msgs = ros_module("actionlib"), ros_module("move_base_msgs.msg")
        rospy = ros_module("rospy")
        nav = self.config.navigation
        self._client = actionlib.SimpleActionClient(nav.action, msgs.MoveBaseAction)
        found = await asyncio.to_thread(self._client.wait_for_server,
                                        rospy.Duration(self.config.connect_timeout))
        if not found:
            raise UsageError(f"{self.robot}: no move_base action server {nav.action} within "
                             f"{self.config.connect_timeout:g} s: is the robot's navigation "
                             "running?", param="ros_config")
        self._server_uri = await asyncio.to_thread(publisher_uri, f"{nav.action}/status")
        geometry = ros_module("geometry_msgs.msg")
        self._pose_sub = rospy.Subscriber(self.config.pose.topic, geometry.PoseWithCovarianceStamped,
                                          self._on_pose, queue_size=1)
        if self.config.detection.kind == "topic":
            self._detections = DetectionsTopic(self.config.detection.name)
        log.info("%s: ROS 1 robot ready (%s, master %s)", self.robot, nav.action, master_uri())

    def _on_pose(self, msg: Any) -> None:
        self.body.pose = pose_of_message(msg)

    async def execute(self, call: SkillCall) -> Outcome:
        """Run one skill on the robot; a dead master or node is a halted robot."""
        halted = await self._halted()
        if halted is not None:
            return halted
        if call.skill is Skill.NAVIGATION:
            return await self._navigate(call)
        if call.skill is Skill.OBJECT_DETECTION and self._detections is not None:
            return await self._detect_on_topic(call)
        outcome = await self._service(call, self.config.interface(call.skill))
        self._note(call, outcome)
        return outcome

    async def cancel(self) -> None:
        """Preempt the goal in progress (its deadline passed or the coordinator cancelled it)."""
        if self._client is not None:
            self._client.cancel_goal()

    async def close(self) -> None:
        """Cancel any goal and stop listening (the node ends with the process)."""
        await self.cancel()
        for sub in (self._pose_sub, self._detections):
            if sub is not None:
                sub.unregister()

    async def _halted(self) -> Outcome | None:
        """A halted outcome when the master or the move_base node does not answer, else None."""
        period = self.config.liveness_period
        if not await asyncio.to_thread(master_alive, period):
            return Outcome.failure(f"robot halted: the ROS master at {master_uri()} does not "
                                   "answer", halted=True)
        uri = self._server_uri
        if uri is not None and not await asyncio.to_thread(node_alive, uri, period):
            return Outcome.failure(f"robot halted: the node serving "
                                   f"{self.config.navigation.action} does not answer", halted=True)
        return None

    async def _navigate(self, call: SkillCall) -> Outcome:
        """Send the goal, await its end while checking liveness; cancel it when cancelled."""
        pose = call.pose or self.config.places.get(call.argument)
        if pose is None:
            return Outcome.failure(f"no pose for place {call.argument}: the robot's knowledge has "
                                   "none and the ROS config's places do not name it")
        loop, started = asyncio.get_running_loop(), time.monotonic()
        done: asyncio.Future[int] = loop.create_future()
        self._client.send_goal(move_base_goal(pose), done_cb=lambda state, _result:
                               loop.call_soon_threadsafe(_settle, done, int(state)))
        try:
            state = await self._await_live(done, self.config.navigation.timeout)
        except asyncio.CancelledError:
            self._client.cancel_goal()
            raise
        if isinstance(state, Outcome):
            return state
        outcome = goal_outcome(state, self._client.get_goal_status_text(), call.argument,
                               time.monotonic() - started)
        self._note(call, outcome)
        return outcome

    async def _await_live(self, done: Awaitable[T], timeout: float) -> T | Outcome:
        """``done``'s result, checking liveness every period; a timeout cancels the goal."""
        task = asyncio.ensure_future(done)
        deadline = time.monotonic() + timeout
        try:
            while True:
                try:
                    return await asyncio.wait_for(asyncio.shield(task), self.config.liveness_period)
                except TimeoutError:
                    pass
                halted = await self._halted()
                if halted is not None:
                    return halted
                if time.monotonic() > deadline:
                    self._client.cancel_goal()
                    return Outcome.failure(f"timed out after {timeout:g} s (goal cancelled)")
        finally:
            task.cancel()

    async def _service(self, call: SkillCall, spec: SkillInterface) -> Outcome:
        """Call the skill's service with the argument; its response's success and message."""
        from onsite.ros.skill_srv import service_class

        rospy, started = ros_module("rospy"), time.monotonic()
        proxy = rospy.ServiceProxy(spec.name, service_class(spec.type))
        work = asyncio.ensure_future(asyncio.to_thread(proxy.call, **{spec.request: call.argument}))
        try:
            reply = await asyncio.wait_for(work, spec.timeout)
        except TimeoutError:
            return Outcome.failure(f"{call.skill.value}: {spec.name} did not answer within "
                                   f"{spec.timeout:g} s")
        except (rospy.ServiceException, OSError) as err:
            halted = await self._halted()
            return halted or Outcome.failure(f"robot halted: service {spec.name} does not answer"
                                             f" ({err})", halted=True)
        took = time.monotonic() - started
        if bool(getattr(reply, spec.success)):
            return Outcome.success(duration=took)
        reason = str(getattr(reply, spec.message, "") or f"{call.skill.value} failed")
        return Outcome.failure(reason, duration=took)

    async def _detect_on_topic(self, call: SkillCall) -> Outcome:
        """The first detections after the call: did they hold the label?"""
        assert self._detections is not None
        spec, started = self.config.detection, time.monotonic()
        labels = await self._detections.next_after(started, spec.timeout)
        if labels is None:
            halted = await self._halted()
            return halted or Outcome.failure(f"no detections on {spec.name} within "
                                             f"{spec.timeout:g} s")
        took = time.monotonic() - started
        if call.argument in labels:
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


def _settle(future: asyncio.Future[int], state: int) -> None:
    if not future.done():
        future.set_result(state)
