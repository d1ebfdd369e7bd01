"""``ros1``: a ROS 1 robot as an onsite robot backend, through its own interfaces.

Navigation sends a ``move_base`` goal at the call's pose (else the config's pose for the place);
detection, pick and place call the services or actions (or await the detections topic) the config names.
While anything runs the master and the serving node are checked every ``liveness_period``: a
dead master or node halts the robot instead of hanging it. Pick and place may instead be action
goals (``onsite_msgs/SkillAction`` or the robot's own type). A deadline or cancel (the task is
cancelled, or ``cancel()``) preempts the goal with ``cancel_goal``.
"""

from __future__ import annotations

import asyncio
import logging
import time
from pathlib import Path
from typing import Any

from onsite.core.skills import Outcome, Skill, SkillCall
from onsite.errors import UsageError
from onsite.ros.config import ActionInterface, RosConfig, SkillInterface, load_ros_config
from onsite.ros.detections import DetectionsTopic
from onsite.ros.driven import InterfacesBackend, fill_pose
from onsite.ros.goals import GoalClient
from onsite.ros.navigation import (
    SUCCEEDED,
    goal_outcome,
    move_base_goal,
    pose_of_message,
    pose_of_transform,
)
from onsite.ros.runtime import init_node, master_uri, ros_module
from onsite.ros.skill_action import action_class

log = logging.getLogger(__name__)


def check_interface(skill: Skill, spec: SkillInterface | ActionInterface) -> None:
    """The config's type for ``skill`` is installed and has the fields the config names (the
    request or goal field, the success and message fields), else one UsageError line: a robot
    that would fail every call of that skill does not start."""
    from onsite.ros.skill_srv import service_class

    if isinstance(spec, SkillInterface) and spec.kind == "topic":
        return
    if isinstance(spec, ActionInterface):
        action = action_class(spec.type)()
        given, answer = action.action_goal.goal, action.action_result.result
        fields = {"goal": spec.goal, "message": spec.message, "pose": spec.pose,
                  **({"success": spec.success} if spec.success else {})}
    else:
        service = service_class(spec.type)
        given, answer = service._request_class(), service._response_class()
        fields = {"request": spec.request, "success": spec.success, "message": spec.message,
                  "pose": spec.pose}
    for key, name in fields.items():
        if key in ("request", "goal", "pose", "message") and not name:  # none (Trigger; a pose alone)
            continue
        message = given if key in ("goal", "request", "pose") else answer
        slots = list(getattr(message, "__slots__", ()))
        if name not in slots:
            raise UsageError(f"ROS config: {skill.value}: {spec.type} has no field {name!r} for "
                             f"{key} (its fields: {', '.join(slots) or 'none'}); name one of them",
                             param="ros_config")
        kind = message._slot_types[slots.index(name)]
        if key == "pose" and kind != "geometry_msgs/PoseStamped":
            raise UsageError(f"ROS config: {skill.value}: {spec.type}'s field {name!r} (pose) is "
                             f"{kind}, not geometry_msgs/PoseStamped", param="ros_config")


class Ros1Backend(InterfacesBackend):
    """Drives one ROS 1 robot; ``config`` is a ``RosConfig`` or its YAML file."""

    config: RosConfig

    def __init__(self, robot: str, config: RosConfig | Path):
        super().__init__(robot, config if isinstance(config, RosConfig) else load_ros_config(config))
        self._nav: GoalClient | None = None
        self._actions: dict[Skill, GoalClient] = {}
        self._detections: DetectionsTopic | None = None
        self._pose_sub: Any = None
        self._keep_tf: tuple[Any, Any] | None = None  # tf's buffer and listener, while it lives
        self._pose_timer: Any = None

    async def setup(self) -> None:
        """Start this process's node, then check every interface of the config: the move_base
        action server, each skill's type and fields, its action server or service, then follow
        the pose (a topic or tf)."""
        await asyncio.to_thread(init_node, f"onsite_{self.robot}")
        nav = self.config.navigation
        period, wait = self.config.liveness_period, self.config.connect_timeout
        self._nav = GoalClient(nav.action, ros_module("move_base_msgs.msg").MoveBaseAction, period)
        if not await self._nav.connect(wait):
            raise UsageError(f"{self.robot}: no move_base action server {nav.action} within "
                             f"{wait:g} s: is the robot's navigation running?", param="ros_config")
        for skill in (Skill.OBJECT_DETECTION, Skill.PICK, Skill.PLACE):
            check_interface(skill, self.config.interface(skill))
        for skill in (Skill.PICK, Skill.PLACE):
            spec = self.config.interface(skill)
            if isinstance(spec, ActionInterface):
                goals = GoalClient(spec.name, action_class(spec.type), period)
                if not await goals.connect(wait):
                    raise UsageError(f"{self.robot}: no {skill.value} action server {spec.name} "
                                     f"within {wait:g} s", param="ros_config")
                self._actions[skill] = goals
        await self._services_answer(wait)
        self._follow_pose()
        if self.config.detection.kind == "topic":
            self._detections = DetectionsTopic(self.config.detection)
        log.info("%s: ROS 1 robot ready (%s, master %s)", self.robot, nav.action, master_uri())

    async def _services_answer(self, wait: float) -> None:
        """Every skill served as a service is there within ``wait`` s, else one line."""
        rospy = ros_module("rospy")
        for skill in (Skill.OBJECT_DETECTION, Skill.PICK, Skill.PLACE):
            spec = self.config.interface(skill)
            if isinstance(spec, SkillInterface) and spec.kind == "service":
                try:
                    await asyncio.to_thread(rospy.wait_for_service, spec.name, wait)
                except rospy.ROSException as err:
                    raise UsageError(f"{self.robot}: no {skill.value} service {spec.name} within "
                                     f"{wait:g} s: is the robot's {skill.value} running?",
                                     param="ros_config") from err

    def _follow_pose(self) -> None:
        """Keep the body's pose: from tf (map -> base) every liveness period, or the pose topic."""
        rospy, source = ros_module("rospy"), self.config.pose
        if source.tf is None:
            geometry = ros_module("geometry_msgs.msg")
            self._pose_sub = rospy.Subscriber(source.topic, geometry.PoseWithCovarianceStamped,
                                              self._on_pose, queue_size=1)
            return
        tf2 = ros_module("tf2_ros")
        frames, buffer = source.tf, tf2.Buffer()
        self._keep_tf = (buffer, tf2.TransformListener(buffer))

        def look(_: Any) -> None:
            try:
                moved = buffer.lookup_transform(frames.map, frames.base, rospy.Time(0))
            except (tf2.LookupException, tf2.ConnectivityException, tf2.ExtrapolationException):
                return  # not yet published, or the frames are not connected: the pose stays
            self.body.pose = pose_of_transform(moved, frames.map)

        self._pose_timer = rospy.Timer(rospy.Duration(self.config.liveness_period), look)

    def _on_pose(self, msg: Any) -> None:
        self.body.pose = pose_of_message(msg)

    async def close(self) -> None:
        """Cancel any goal and stop listening (the node ends with the process)."""
        await self.cancel()
        for sub in (self._pose_sub, self._detections):
            if sub is not None:
                sub.unregister()
        if self._pose_timer is not None:
            self._pose_timer.shutdown()

    async def _halted(self) -> Outcome | None:
        """A halted outcome when the master or the move_base node does not answer, else None."""
        assert self._nav is not None
        return await self._nav.halted()

    async def _navigate(self, call: SkillCall) -> Outcome:
        """Send the goal, await its end while checking liveness; a cancel preempts it."""
        pose = call.pose or self.config.places[call.argument]
        assert self._nav is not None
        started = time.monotonic()
        state = await self._nav.run(move_base_goal(pose), self.config.navigation.timeout)
        if isinstance(state, Outcome):
            return state
        return goal_outcome(state, self._nav.client.get_goal_status_text(),
                            f"navigation to {call.argument}", time.monotonic() - started)

    async def _action(self, call: SkillCall, spec: ActionInterface) -> Outcome:
        """Send the skill's goal (its goal field <- the argument), await its end; the result's
        success and message fields say whether a SUCCEEDED goal worked."""
        seen = self.object_pose(call, spec)
        if isinstance(seen, Outcome):
            return seen
        goals, started = self._actions[call.skill], time.monotonic()
        goal = type(goals.client.action_client.ActionSpec().action_goal.goal)()
        if spec.goal:
            setattr(goal, spec.goal, call.argument)
        if seen is not None:
            fill_pose(goal, spec.pose, seen, ros_module("rospy").Time.now())
        state = await goals.run(goal, spec.timeout)
        if isinstance(state, Outcome):
            return state
        took, result = time.monotonic() - started, goals.client.get_result()
        reason = str(getattr(result, spec.message, "") or "") if result is not None else ""
        if state == SUCCEEDED and spec.success and not bool(getattr(result, spec.success, False)):
            return Outcome.failure(reason or f"{call.skill.value} failed", duration=took)
        text = goals.client.get_goal_status_text() or reason
        return goal_outcome(state, text, f"{call.skill.value} {call.argument}", took)

    async def _service(self, call: SkillCall, spec: SkillInterface) -> Outcome:
        """Call the skill's service with the argument; its response's success and message."""
        from onsite.ros.skill_srv import service_class

        seen = self.object_pose(call, spec)
        if isinstance(seen, Outcome):
            return seen
        rospy, started = ros_module("rospy"), time.monotonic()
        kind = service_class(spec.type)
        proxy, request = rospy.ServiceProxy(spec.name, kind), kind._request_class()
        if spec.request:
            setattr(request, spec.request, call.argument)
        if seen is not None:
            fill_pose(request, spec.pose, seen, rospy.Time.now())
        work = asyncio.ensure_future(asyncio.to_thread(proxy.call, request))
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
