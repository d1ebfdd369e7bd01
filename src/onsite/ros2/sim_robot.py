"""``onsite ros2 sim-robot``: the simulated household's robot behind real ROS 2 interfaces.

Under ``/<robot>``: Nav2's ``navigate_to_pose`` action server (``nav2_msgs/action/NavigateToPose``)
that drives at the robot's speed (times the time scale) with Nav2's feedback and ``amcl_pose`` as
it goes; ``detect``, ``pick`` and ``place`` services (``onsite_msgs/srv/Skill``), ``pick_action``
and ``place_action`` action servers (``onsite_msgs/action/Skill``) and a ``detections`` topic,
all backed by ``onsite.sim``'s robot, so outcomes, durations and failures are the simulator's.
"""

from __future__ import annotations

import importlib
import json
import logging
import math
import threading
import time
from collections.abc import Callable
from typing import Any

from onsite.core.skills import Pose, Skill, SkillCall
from onsite.ros.navigation import pose_of_message
from onsite.ros.sim_body import SimBody
from onsite.ros.sim_config import VISION_SCORE, VISION_TOPIC
from onsite.ros2.backend import set_pose
from onsite.ros2.runtime import interface, node, shutdown
from onsite.scenario import Scenario

log = logging.getLogger(__name__)
TICK = 0.02
"""Wall seconds between pose updates, feedback and cancel checks while a goal runs."""
IDLE_POSE = 0.5
"""Wall seconds between pose messages while the robot stands."""
STOP_WAIT = 1.0
"""Seconds a stopping node waits for its goals in progress to be aborted."""
UNKNOWN = 9000
"""NavigateToPose's result code for a failure of no other kind (Nav2 Kilted's UNKNOWN)."""


class SimRos2Robot(SimBody):
    """One simulated robot as a ROS 2 node (constructed idle; ``start()`` brings it up)."""

    def start(self) -> None:
        """Start the node and every interface."""
        action_mod = importlib.import_module("rclpy.action")
        group = importlib.import_module("rclpy.callback_groups").ReentrantCallbackGroup()
        self._node = node(f"onsite_sim_{self.robot}")
        self._nav = interface("nav2_msgs/action/NavigateToPose")
        skill_srv, skill_action = interface("onsite_msgs/srv/Skill"), interface("onsite_msgs/action/Skill")
        qos = importlib.import_module("rclpy.qos")
        latched = qos.QoSProfile(depth=1, durability=qos.DurabilityPolicy.TRANSIENT_LOCAL)
        self._pose_pub = self._node.create_publisher(
            interface("geometry_msgs/msg/PoseWithCovarianceStamped"), f"{self.ns}/amcl_pose", latched)
        self._labels_pub = self._node.create_publisher(interface("std_msgs/msg/String"),
                                                       f"{self.ns}/detections", 10)
        self._vision_pub = self._node.create_publisher(interface("vision_msgs/msg/Detection3DArray"),
                                                       f"{self.ns}/{VISION_TOPIC}", 10)
        self._tf_pub = self._node.create_publisher(interface("tf2_msgs/msg/TFMessage"), f"{self.ns}/tf", 100)
        tf_static = self._node.create_publisher(interface("tf2_msgs/msg/TFMessage"),
                                                f"{self.ns}/tf_static", qos.QoSProfile(
                                                    depth=1, durability=qos.DurabilityPolicy.TRANSIENT_LOCAL,
                                                    reliability=qos.ReliabilityPolicy.RELIABLE))
        tf_static.publish(self._tf("map", "odom", Pose(x=0.0, y=0.0)))
        self._keep.append(tf_static)
        accept = action_mod.CancelResponse.ACCEPT
        self._keep.append(action_mod.ActionServer(
            self._node, self._nav, f"{self.ns}/navigate_to_pose", self._counted(self._drive),
            cancel_callback=lambda _request: accept, callback_group=group))
        for leaf, skill in (("detect", Skill.OBJECT_DETECTION), ("pick", Skill.PICK),
                            ("place", Skill.PLACE)):
            self._keep.append(self._node.create_service(
                skill_srv, f"{self.ns}/{leaf}", self._handler(skill), callback_group=group))
        for leaf, skill in (("pick", Skill.PICK), ("place", Skill.PLACE)):
            self._keep.append(action_mod.ActionServer(
                self._node, skill_action, f"{self.ns}/{leaf}_action", self._counted(self._skill_goal(skill)),
                cancel_callback=lambda _request: accept, callback_group=group))
        self._publish_pose()
        threading.Thread(target=self._publish_loop, daemon=True).start()
        log.info("simulated ROS 2 robot %s up under %s", self.robot, self.ns)

    def _handler(self, skill: Skill) -> Callable[[Any, Any], Any]:
        """A service handler: the simulated skill, its duration slept, then its answer."""
        def handle(request: Any, response: Any) -> Any:
            outcome = self._act(SkillCall(skill=skill, argument=request.argument))
            time.sleep(max(outcome.duration, 0.0) * self.time_scale)
            response.success, response.message = outcome.ok, outcome.reason or ""
            return response
        return handle

    def _counted(self, execute: Callable[[Any], Any]) -> Callable[[Any], Any]:
        """``execute`` as a goal in progress, counted so that a stop waits for its abort."""
        def run(handle: Any) -> Any:
            with self._goal():
                return execute(handle)
        return run

    def _ended(self, handle: Any, result: Any) -> bool:
        """Whether the goal ends now: cancelled by its client, or aborted (the node stopping)."""
        if handle.is_cancel_requested:
            handle.canceled()
            return True
        if self.stopping.is_set():
            if hasattr(result, "error_msg"):
                result.error_code, result.error_msg = UNKNOWN, "stopped: the robot is shutting down"
            handle.abort()
            return True
        return False

    def _skill_goal(self, skill: Skill) -> Callable[[Any], Any]:
        """An ``onsite_msgs/action/Skill`` goal: the skill's duration waited (a cancel ends it,
        nothing done), then the simulated skill; a failure aborts with its reason."""
        def execute(handle: Any) -> Any:
            result = interface("onsite_msgs/action/Skill").Result()
            wait = self.sc.simulator.durations.get(skill, 0.0) * self.time_scale
            began = time.monotonic()
            while time.monotonic() - began < wait:
                if self._ended(handle, result):
                    return result
                time.sleep(min(TICK, max(wait - (time.monotonic() - began), 0.0)))
            outcome = self._act(SkillCall(skill=skill, argument=handle.request.argument))
            result.success, result.message = outcome.ok, outcome.reason or ""
            (handle.succeed if outcome.ok else handle.abort)()
            return result
        return execute

    def _drive(self, handle: Any) -> Any:
        """Drive to the goal's room over the simulated travel time with Nav2's feedback; a
        cancel stops it where it is, nothing reached."""
        target, result = pose_of_message(handle.request.pose), self._nav.Result()
        outcome, before = self._set_out(target)
        start, wall = self.pose, max(outcome.duration, 0.0) * self.time_scale
        began, self.driving = time.monotonic(), True
        try:
            while (done := (time.monotonic() - began) / wall if wall > 0 else 1.0) < 1.0:
                if self._ended(handle, result):
                    self._turn_back(before)
                    return result
                if outcome.ok:
                    self._move(start, target, done)
                    handle.publish_feedback(self._feedback(start, target, done, wall))
                time.sleep(min(TICK, (1 - done) * wall))  # a short drive is not rounded up to a tick
        finally:
            self.driving = False
        if not outcome.ok:
            result.error_code, result.error_msg = UNKNOWN, outcome.reason or "navigation failed"
            handle.abort()
            return result
        self._move(start, target, 1.0)
        handle.succeed()
        return result

    def _feedback(self, start: Pose, target: Pose, done: float, wall: float) -> Any:
        """Nav2's feedback ``done`` (0..1) of the way: pose, time so far and left, distance left."""
        feedback = self._nav.Feedback()
        set_pose(feedback.current_pose, self.pose, self._node.get_clock().now().to_msg())
        for field, seconds in (("navigation_time", done * wall), ("estimated_time_remaining",
                                                                   (1 - done) * wall)):
            duration = getattr(feedback, field)
            duration.sec, duration.nanosec = int(seconds), int((seconds % 1) * 1e9)
        feedback.distance_remaining = float(math.dist((start.x, start.y), (target.x, target.y))
                                            * (1 - done))
        return feedback

    def _publish_pose(self) -> None:
        msg = interface("geometry_msgs/msg/PoseWithCovarianceStamped")()
        set_pose(msg, self.pose, self._node.get_clock().now().to_msg())
        self._pose_pub.publish(msg)
        self._tf_pub.publish(self._tf("odom", "base_link", self.pose))

    def _tf(self, parent: str, child: str, pose: Pose) -> Any:
        """A ``TFMessage`` of one transform: ``child`` at ``pose`` in ``parent`` (the robot's tf:
        ``map -> odom`` the identity, latched; ``odom -> base_link`` its pose)."""
        msg = interface("tf2_msgs/msg/TFMessage")()
        stamped = interface("geometry_msgs/msg/TransformStamped")()
        stamped.header.stamp = self._node.get_clock().now().to_msg()
        stamped.header.frame_id, stamped.child_frame_id = parent, child
        stamped.transform.translation.x, stamped.transform.translation.y = float(pose.x), float(pose.y)
        stamped.transform.rotation.z = math.sin(pose.yaw / 2)
        stamped.transform.rotation.w = math.cos(pose.yaw / 2)
        msg.transforms = [stamped]
        return msg

    def _publish_loop(self) -> None:
        """Publish the objects seen in the robot's room once per detection time (none while
        driving; what it publishes counts as detected, so pick can follow), and the pose every
        ``IDLE_POSE`` s while it stands."""
        period = self._detection_period(TICK)
        last_seen = last_pose = time.monotonic()
        while not self.stopping.wait(min(period, IDLE_POSE)):
            now = time.monotonic()
            if now - last_seen >= period:
                msg, seen = interface("std_msgs/msg/String")(), self._seen()
                msg.data = json.dumps(seen)
                self._labels_pub.publish(msg)
                self._vision_pub.publish(self._detections(seen))
                last_seen = now
            if now - last_pose >= IDLE_POSE and not self.driving:
                self._publish_pose()
                last_pose = now

    def _detections(self, seen: list[str]) -> Any:
        """A ``vision_msgs/msg/Detection3DArray`` of ``seen``: one detection each, at the robot,
        its label as the class id and ``VISION_SCORE``."""
        msg = interface("vision_msgs/msg/Detection3DArray")()
        msg.header.stamp, msg.header.frame_id = self._node.get_clock().now().to_msg(), "map"
        for label in seen:
            detection = interface("vision_msgs/msg/Detection3D")()
            hypothesis = interface("vision_msgs/msg/ObjectHypothesisWithPose")()
            hypothesis.hypothesis.class_id, hypothesis.hypothesis.score = label, VISION_SCORE
            hypothesis.pose.pose.position.x, hypothesis.pose.pose.position.y = self.pose.x, self.pose.y
            detection.header, detection.results = msg.header, [hypothesis]
            detection.bbox.center = hypothesis.pose.pose
            msg.detections.append(detection)
        return msg

    def stop(self, timeout: float = STOP_WAIT) -> None:
        """Abort every goal in progress (each client is told), then shut the node down."""
        self._wait_goals_ended(timeout)
        shutdown()  # the node's servers go with it


def serve_sim_robot(sc: Scenario, robot: str, time_scale: float, seed: int,
                    stop: threading.Event, ready: Callable[[], None] | None = None) -> None:
    """Run the simulated robot until ``stop`` is set, then shut its node down; ``ready`` is
    called once every interface is up (a config written then is one a robot can use at once)."""
    robot_node = SimRos2Robot(sc, robot, time_scale, seed)
    robot_node.start()
    if ready is not None:
        ready()
    stop.wait()
    robot_node.stop()
