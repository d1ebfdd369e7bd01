"""``ros2``: a ROS 2 robot as an onsite robot backend, through its own interfaces.

Navigation sends Nav2's ``NavigateToPose`` goal at the call's pose (else the config's pose for
the place); its feedback updates the robot's pose and progress. Detection, pick and place call
the services or actions (or await the detections topic) the config names. While a call runs its
server is checked every ``liveness_period``: a server gone from the graph halts the robot. A
deadline or a cancel cancels the goal (``cancel_goal_async``).
"""

from __future__ import annotations

import asyncio
import logging
import math
import time
from pathlib import Path
from typing import Any

from onsite.core.skills import Outcome, Pose, Skill, SkillCall
from onsite.errors import UsageError
from onsite.execution.backend import Progress
from onsite.ros.config import ActionInterface, SkillInterface
from onsite.ros.detections import LatestLabels, parser
from onsite.ros.driven import InterfacesBackend, fill_pose
from onsite.ros.navigation import pose_of_message
from onsite.ros2.checks import navigation_type, skill_type
from onsite.ros2.config import Ros2Config, Tf2Frames, load_ros2_config
from onsite.ros2.goals import STATUS, SUCCEEDED, ActionGoals, gone
from onsite.ros2.runtime import in_thread, interface, node, settled, shutdown
from onsite.ros2.tf_tree import TfTree

log = logging.getLogger(__name__)
MANIPULATION = (Skill.OBJECT_DETECTION, Skill.PICK, Skill.PLACE)


def resolve(namespace: str, name: str) -> str:
    """``name`` under the robot's namespace, unless it is absolute."""
    if name.startswith("/") or not namespace:
        return name
    return f"{namespace.rstrip('/')}/{name}"


class Ros2Backend(InterfacesBackend):
    """Drives one ROS 2 robot; ``config`` is a ``Ros2Config`` or its YAML file."""

    config: Ros2Config

    def __init__(self, robot: str, config: Ros2Config | Path):
        super().__init__(robot, config if isinstance(config, Ros2Config) else load_ros2_config(config))
        self._feedback: Progress | None = None
        """The navigation in progress as Nav2's feedback last said (None: none in progress)."""
        self._node: Any = None
        self._nav: ActionGoals | None = None
        self._actions: dict[Skill, ActionGoals] = {}
        self._services: dict[Skill, tuple[Any, type[Any]]] = {}
        self._detections: LatestLabels | None = None
        self._keep: list[Any] = []

    def name(self, name: str) -> str:
        return resolve(self.config.namespace, name)

    async def setup(self) -> None:
        """Start this process's node, check every type and field of the config, then find every
        server within ``connect_timeout``; each problem is one line."""
        config, wait = self.config, self.config.connect_timeout
        self._node = await in_thread(node, f"onsite_{self.robot}")
        await in_thread(self._node.get_node_names_and_namespaces)  # the graph answers
        nav = navigation_type(config)
        types = {skill: skill_type(skill, config.interface(skill)) for skill in MANIPULATION
                 if not (isinstance(s := config.interface(skill), SkillInterface) and s.kind == "topic")}
        self._nav = ActionGoals(self._node, nav, self.name(config.navigation.action), config.liveness_period)
        if not await self._nav.connect(wait):
            raise UsageError(f"{self.robot}: no NavigateToPose action server {self._nav.name} within "
                             f"{wait:g} s: is the robot's navigation (Nav2) running?", param="ros_config")
        for skill, found in types.items():
            await self._connect(skill, found, wait)
        self._follow()
        log.info("%s: ROS 2 robot ready (%s)", self.robot, self._nav.name)

    async def _connect(self, skill: Skill, found: type[Any], wait: float) -> None:
        """Find ``skill``'s action or service server within ``wait`` s, else one line."""
        spec = self.config.interface(skill)
        if isinstance(spec, ActionInterface):
            goals = ActionGoals(self._node, found, self.name(spec.name), self.config.liveness_period)
            if not await goals.connect(wait):
                raise UsageError(f"{self.robot}: no {skill.value} action server {goals.name} within "
                                 f"{wait:g} s", param="ros_config")
            self._actions[skill] = goals
            return
        client = self._node.create_client(found, self.name(spec.name))
        if not await in_thread(client.wait_for_service, wait):
            raise UsageError(f"{self.robot}: no {skill.value} service {self.name(spec.name)} within "
                             f"{wait:g} s: is the robot's {skill.value} running?", param="ros_config")
        self._services[skill] = (client, found)

    def _follow(self) -> None:
        """Keep the body's pose from the pose topic or tf, and the detections topic's latest labels."""
        qos = __import__("rclpy.qos", fromlist=["qos_profile_sensor_data"]).qos_profile_sensor_data
        if self.config.pose.tf is not None:
            self._follow_tf(self.config.pose.tf)
        else:
            pose_type = interface("geometry_msgs/msg/PoseWithCovarianceStamped")
            self._keep.append(self._node.create_subscription(
                pose_type, self.name(self.config.pose.topic), self._on_pose, qos))
        spec = self.config.detection
        if spec.kind == "topic":
            self._detections = LatestLabels(self.name(spec.name), parser(spec))
            kind = interface(spec.topic_type.replace("/", "/msg/"))
            self._keep.append(self._node.create_subscription(
                kind, self._detections.topic, self._detections.on_message, 10))

    def _on_pose(self, msg: Any) -> None:
        self.body.pose = pose_of_message(msg)

    def _follow_tf(self, frames: Tf2Frames) -> None:
        """The pose as tf's ``map -> base``, composed again as each ``TFMessage`` arrives on
        ``/tf`` or (latched) ``/tf_static``; unknown until the frames are connected."""
        qos = __import__("rclpy.qos", fromlist=["QoSProfile"])
        message, tree = interface("tf2_msgs/msg/TFMessage"), TfTree()
        latched = qos.QoSProfile(depth=1, durability=qos.DurabilityPolicy.TRANSIENT_LOCAL,
                                 reliability=qos.ReliabilityPolicy.RELIABLE)

        def heard(msg: Any) -> None:
            tree.on_message(msg)
            pose = tree.pose(frames.map, frames.base)
            if pose is not None:
                self.body.pose = pose

        self._keep += [self._node.create_subscription(message, self.name(frames.topic), heard, 100),
                       self._node.create_subscription(message, self.name(frames.static_topic),
                                                      heard, latched)]

    def _on_feedback(self, feedback: Any) -> None:
        """Nav2's feedback: where the robot is now and how far and long it has to go."""
        self.body.pose = pose_of_message(feedback.current_pose)
        self._feedback = feedback_progress(feedback)

    def progress(self) -> Progress:
        """The navigation in progress as Nav2's feedback says: the fraction done (time so far
        over time so far and left), seconds and metres left; nothing before the first feedback."""
        return self._feedback or Progress()

    async def _halted(self) -> Outcome | None:
        """A halted outcome when the navigation server is gone from the graph, else None."""
        assert self._nav is not None
        return self._nav.halted()

    async def close(self) -> None:
        """Cancel any goal and stop listening (the node ends with the process)."""
        await self.cancel()
        for made in self._keep:
            self._node.destroy_subscription(made)
        self._keep.clear()
        shutdown()  # one robot a process: its node ends with it

    async def _navigate(self, call: SkillCall) -> Outcome:
        """Send the NavigateToPose goal, await its end while its server is in the graph."""
        pose = call.pose or self.config.places[call.argument]
        assert self._nav is not None
        goal = self._nav.action.Goal()
        set_pose(goal.pose, pose, self._node.get_clock().now().to_msg())
        goal.behavior_tree = self.config.navigation.behavior_tree
        started = time.monotonic()
        self._feedback = None
        try:
            ended = await self._nav.run(goal, self.config.navigation.timeout, self._on_feedback)
        finally:
            self._feedback = None
        if isinstance(ended, Outcome):
            return ended
        status, result = ended
        took, what = time.monotonic() - started, f"navigation to {call.argument}"
        if status == SUCCEEDED:
            return Outcome.success(duration=took)
        code, text = int(getattr(result, "error_code", 0)), str(getattr(result, "error_msg", ""))
        detail = f"error_code {code}" + (f": {text}" if text else "") if code or text else ""
        return Outcome.failure(_ended(status, what, detail), duration=took)

    async def _action(self, call: SkillCall, spec: ActionInterface) -> Outcome:
        """Send the skill's goal (its goal field <- the argument); SUCCEEDED with the result's
        success field true succeeds, anything else fails with the result's message."""
        seen = self.object_pose(call, spec)
        if isinstance(seen, Outcome):
            return seen
        goals, started = self._actions[call.skill], time.monotonic()
        goal = goals.action.Goal()
        if spec.goal:
            setattr(goal, spec.goal, call.argument)
        if seen is not None:
            fill_pose(goal, spec.pose, seen, self._node.get_clock().now().to_msg())
        ended = await goals.run(goal, spec.timeout)
        if isinstance(ended, Outcome):
            return ended
        status, result = ended
        took, reason = time.monotonic() - started, str(getattr(result, spec.message, "") or "")
        if status == SUCCEEDED and (not spec.success or bool(getattr(result, spec.success))):
            return Outcome.success(duration=took)
        if status == SUCCEEDED:
            return Outcome.failure(reason or f"{call.skill.value} failed", duration=took)
        return Outcome.failure(_ended(status, f"{call.skill.value} {call.argument}", reason), duration=took)

    async def _service(self, call: SkillCall, spec: SkillInterface) -> Outcome:
        """Call the skill's service with the argument, checking its server every liveness
        period; its response's success and message fields."""
        seen = self.object_pose(call, spec)
        if isinstance(seen, Outcome):
            return seen
        client, found = self._services[call.skill]
        request = found.Request()
        if spec.request:
            setattr(request, spec.request, call.argument)
        if seen is not None:
            fill_pose(request, spec.pose, seen, self._node.get_clock().now().to_msg())
        started, loop = time.monotonic(), asyncio.get_running_loop()
        pending = client.call_async(request)
        reply = settled(pending, loop)
        try:
            while True:
                try:
                    answer = await asyncio.wait_for(asyncio.shield(reply), self.config.liveness_period)
                    break
                except TimeoutError:
                    pass
                if not client.service_is_ready():
                    return gone(client.srv_name)
                if time.monotonic() - started > spec.timeout:
                    return Outcome.failure(f"{call.skill.value}: {client.srv_name} did not answer "
                                           f"within {spec.timeout:g} s")
        finally:
            if not pending.done():
                client.remove_pending_request(pending)
            reply.cancel()
        took = time.monotonic() - started
        if bool(getattr(answer, spec.success)):
            return Outcome.success(duration=took)
        return Outcome.failure(str(getattr(answer, spec.message, "") or f"{call.skill.value} failed"),
                               duration=took)

def _ended(status: int, what: str, detail: str) -> str:
    """The reason of a goal that did not succeed: a cancelled one says ``cancelled:`` first."""
    name = STATUS.get(status, f"status {status}")
    tail = f": {detail}" if detail else ""
    return f"cancelled: {what} {name}{tail}" if name == "CANCELED" else f"{what} {name}{tail}"


def seconds(duration: Any) -> float:
    """A ``builtin_interfaces/Duration`` in seconds."""
    return float(duration.sec) + float(duration.nanosec) * 1e-9


def feedback_progress(feedback: Any) -> Progress:
    """Nav2's ``NavigateToPose`` feedback as progress: done = navigation_time / (navigation_time +
    estimated_time_remaining) when Nav2 has an estimate; numbers out of range are not taken."""
    so_far, left = seconds(feedback.navigation_time), seconds(feedback.estimated_time_remaining)
    done = so_far / (so_far + left) if so_far + left > 0 and left > 0 else None
    return Progress.said(done, left if left > 0 else None, float(feedback.distance_remaining))


def set_pose(stamped: Any, pose: Pose, stamp: Any) -> None:
    """Fill a ``geometry_msgs/PoseStamped`` or ``PoseWithCovarianceStamped`` with ``pose`` (its
    yaw as a quaternion about z)."""
    stamped.header.frame_id, stamped.header.stamp = pose.frame, stamp
    inner = stamped.pose.pose if hasattr(stamped.pose, "covariance") else stamped.pose
    inner.position.x, inner.position.y = float(pose.x), float(pose.y)
    inner.orientation.z = math.sin(pose.yaw / 2)
    inner.orientation.w = math.cos(pose.yaw / 2)
