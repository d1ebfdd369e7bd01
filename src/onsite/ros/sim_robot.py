"""``onsite ros sim-robot``: the simulated household's robot behind real ROS 1 interfaces.

Under ``/<robot>``: a ``move_base`` action server that drives at the robot's speed (times the
time scale) publishing ``amcl_pose`` as it goes; ``detect``, ``pick`` and ``place`` services
(``onsite_msgs/Skill``), ``pick_action`` and ``place_action`` action servers
(``onsite_msgs/SkillAction``) and a ``detections`` topic, all backed by ``onsite.sim``'s robot, so
outcomes, durations and failures are the simulator's.
"""

from __future__ import annotations

import json
import logging
import threading
import time
from collections.abc import Callable
from typing import Any

from onsite.core.skills import Pose, Skill, SkillCall
from onsite.ros.navigation import pose_of_message
from onsite.ros.runtime import init_node, ros_module
from onsite.ros.sim_body import SimBody
from onsite.ros.sim_config import VISION_SCORE, VISION_TOPIC, class_ids
from onsite.ros.skill_action import skill_action
from onsite.ros.skill_srv import skill_service
from onsite.ros.vision_types import vision_message
from onsite.scenario import Scenario

log = logging.getLogger(__name__)
TICK = 0.02
"""Wall seconds between pose updates (and preemption checks) while driving."""
STOP_WAIT = 1.0
"""Seconds a stopping node waits for its goals in progress to be aborted."""
STOPPING = "stopped"
"""The first word of a goal's abort text when the robot shuts down mid-goal."""


class SimRosRobot(SimBody):
    """One simulated robot as a ROS node (constructed idle; ``start()`` connects)."""

    def start(self) -> None:
        """Start the node and every interface (the master must be running)."""
        init_node(f"onsite_sim_{self.robot}")
        rospy, actionlib = ros_module("rospy"), ros_module("actionlib")
        msgs, geometry, std = (ros_module(m) for m in ("move_base_msgs.msg", "geometry_msgs.msg",
                                                       "std_msgs.msg"))
        self._pose_pub = rospy.Publisher(f"{self.ns}/amcl_pose", geometry.PoseWithCovarianceStamped,
                                         queue_size=1, latch=True)
        self._labels_pub = rospy.Publisher(f"{self.ns}/detections", std.String, queue_size=1)
        self._vision_pub = rospy.Publisher(f"{self.ns}/{VISION_TOPIC}",
                                           vision_message("vision_msgs/Detection2DArray"), queue_size=1)
        self._ids = {label: int(i) for i, label in class_ids(self.sc).items()}
        tf2 = ros_module("tf2_ros")
        self._tf = tf2.TransformBroadcaster()
        self._tf_static = tf2.StaticTransformBroadcaster()  # kept: it latches map -> odom
        self._tf_static.sendTransform(self._transform("map", f"{self.robot}/odom", Pose(x=0.0, y=0.0)))
        self._server = actionlib.SimpleActionServer(f"{self.ns}/move_base", msgs.MoveBaseAction,
                                                    execute_cb=self._drive, auto_start=False)
        self._server.start()
        srv = skill_service()
        for leaf, skill in (("detect", Skill.OBJECT_DETECTION), ("pick", Skill.PICK),
                            ("place", Skill.PLACE)):
            self._keep.append(rospy.Service(f"{self.ns}/{leaf}", srv, self._handler(skill)))
        for leaf, skill in (("pick", Skill.PICK), ("place", Skill.PLACE)):
            self._keep.append(self._skill_server(f"{self.ns}/{leaf}_action", skill))
        self._publish_pose()
        threading.Thread(target=self._publish_detections, daemon=True).start()
        log.info("simulated ROS robot %s up under %s", self.robot, self.ns)

    def _handler(self, skill: Skill) -> Callable[[Any], Any]:
        """A service handler: the simulated skill, its duration slept, then its answer."""
        response = skill_service()._response_class

        def handle(request: Any) -> Any:
            outcome = self._act(SkillCall(skill=skill, argument=request.argument))
            time.sleep(max(outcome.duration, 0.0) * self.time_scale)
            return response(success=outcome.ok, message=outcome.reason or "")
        return handle

    def _skill_server(self, name: str, skill: Skill) -> Any:
        """An ``onsite_msgs/SkillAction`` server: the skill's duration waited (a cancel preempts
        it, nothing done), then the simulated skill; a failure aborts with its reason."""
        family = skill_action()
        server: Any = None

        def execute(goal: Any) -> None:
            with self._goal():
                act(goal)

        def act(goal: Any) -> None:
            wait = self.sc.simulator.durations.get(skill, 0.0) * self.time_scale
            began = time.monotonic()
            while time.monotonic() - began < wait:
                if self._ended(server):
                    return
                time.sleep(TICK)
            outcome = self._act(SkillCall(skill=skill, argument=goal.argument))
            result = family["SkillResult"](success=outcome.ok, message=outcome.reason or "")
            if outcome.ok:
                server.set_succeeded(result)
            else:
                server.set_aborted(result, text=outcome.reason or f"{skill.value} failed")
        server = ros_module("actionlib").SimpleActionServer(name, family["SkillAction"],
                                                            execute_cb=execute, auto_start=False)
        server.start()
        return server

    def _ended(self, server: Any) -> bool:
        """Whether the goal in progress ends now: preempted by its client, or aborted because
        the node is stopping (told to the client while ROS still runs)."""
        if server.is_preempt_requested():
            server.set_preempted(text="goal cancelled")
            return True
        if ros_module("rospy").is_shutdown():  # ROS is down already: no client to tell
            return True
        if self.stopping.is_set():
            server.set_aborted(text=f"{STOPPING}: the robot is shutting down")
            return True
        return False

    def stop(self, timeout: float = STOP_WAIT) -> None:
        """Abort every goal in progress (each client is told), stop the action servers' status
        timers, then shut the node down."""
        self._wait_goals_ended(timeout)
        self._stop_status_timers()
        ros_module("rospy").signal_shutdown("onsite ros sim-robot stopping")

    def _stop_status_timers(self) -> None:
        """actionlib publishes each server's status from a timer thread of its own, which would
        publish to a topic the shutdown just closed: stopped first, and waited for (one period)."""
        timers = [getattr(getattr(server, "action_server", None), "status_timer", None)
                  for server in [self._server, *self._keep]]
        for timer in filter(None, timers):
            timer.shutdown()
        for timer in filter(None, timers):
            timer.join(1.0)

    def _drive(self, goal: Any) -> None:
        with self._goal():
            self._drive_to(goal)

    def _drive_to(self, goal: Any) -> None:
        """Drive to the goal's room over the simulated travel time; a preempt stops it there."""
        target = pose_of_message(goal.target_pose)
        outcome, before = self._set_out(target)
        start, wall = self.pose, max(outcome.duration, 0.0) * self.time_scale
        began, self.driving = time.monotonic(), True
        try:
            while (done := (time.monotonic() - began) / wall if wall > 0 else 1.0) < 1.0:
                if self._ended(self._server):
                    self._turn_back(before)
                    return
                if outcome.ok:
                    self._move(start, target, done)
                time.sleep(TICK)
        finally:
            self.driving = False
        if not outcome.ok:
            self._server.set_aborted(text=outcome.reason or "navigation failed")
            return
        self._move(start, target, 1.0)
        self._server.set_succeeded()

    def _publish_pose(self) -> None:
        import math

        msg = ros_module("geometry_msgs.msg").PoseWithCovarianceStamped()
        msg.header.frame_id, msg.header.stamp = "map", ros_module("rospy").Time.now()
        msg.pose.pose.position.x, msg.pose.pose.position.y = self.pose.x, self.pose.y
        msg.pose.pose.orientation.z = math.sin(self.pose.yaw / 2)
        msg.pose.pose.orientation.w = math.cos(self.pose.yaw / 2)
        self._say(self._pose_pub, msg)
        self._say(self._tf.pub_tf, ros_module("tf2_msgs.msg").TFMessage(
            [self._transform(f"{self.robot}/odom", f"{self.robot}/base_link", self.pose)]))

    def _transform(self, parent: str, child: str, pose: Pose) -> Any:
        """``child`` at ``pose`` in ``parent`` as a ``TransformStamped`` (the robot's tf: ``map
        -> ID/odom`` the identity, latched; ``ID/odom -> ID/base_link`` its pose)."""
        import math

        made = ros_module("geometry_msgs.msg").TransformStamped()
        made.header.stamp, made.header.frame_id = ros_module("rospy").Time.now(), parent
        made.child_frame_id = child
        made.transform.translation.x, made.transform.translation.y = pose.x, pose.y
        made.transform.rotation.z = math.sin(pose.yaw / 2)
        made.transform.rotation.w = math.cos(pose.yaw / 2)
        return made

    def _publish_detections(self) -> None:
        """Publish the objects seen in the robot's room, once per detection time (none while
        driving); what it publishes counts as detected, so pick can follow."""
        rospy, period = ros_module("rospy"), self._detection_period(TICK)
        while not self.stopping.wait(period) and not rospy.is_shutdown():
            seen = self._seen()
            self._say(self._labels_pub, json.dumps(seen))
            self._say(self._vision_pub, self._detections(seen))

    def _detections(self, seen: list[str]) -> Any:
        """A ``vision_msgs/Detection2DArray`` of ``seen``: one detection each, its class id and
        ``VISION_SCORE``."""
        msg = vision_message("vision_msgs/Detection2DArray")()
        msg.header.stamp, msg.header.frame_id = ros_module("rospy").Time.now(), "camera"
        for label in seen:
            detection = vision_message("vision_msgs/Detection2D")()
            hypothesis = vision_message("vision_msgs/ObjectHypothesisWithPose")()
            hypothesis.id, hypothesis.score = self._ids[label], VISION_SCORE
            detection.header, detection.results = msg.header, [hypothesis]
            msg.detections.append(detection)
        return msg

    def _say(self, topic: Any, msg: Any) -> None:
        """Publish ``msg``; a topic closed because the node is shutting down (a signal may close
        it between a check and the publish, from any thread) is the end, not an error."""
        rospy = ros_module("rospy")
        try:
            topic.publish(msg)
        except rospy.ROSException:
            if not (rospy.is_shutdown() or self.stopping.is_set()):
                raise


def serve_sim_robot(sc: Scenario, robot: str, time_scale: float, seed: int,
                    stop: threading.Event) -> None:
    """Run the simulated robot until ``stop`` is set, then shut its node down."""
    node = SimRosRobot(sc, robot, time_scale, seed)
    node.start()
    stop.wait()
    node.stop()
