"""Navigation over ``move_base``: a place's pose as a ``MoveBaseGoal``, the goal's end as an
outcome (ABORTED, REJECTED, PREEMPTED become failures with their reason)."""

from __future__ import annotations

from typing import Any

from onsite.core.skills import Outcome, Pose
from onsite.ros.runtime import ros_module

GOAL_STATES = {0: "PENDING", 1: "ACTIVE", 2: "PREEMPTED", 3: "SUCCEEDED", 4: "ABORTED",
               5: "REJECTED", 6: "PREEMPTING", 7: "RECALLING", 8: "RECALLED", 9: "LOST"}
"""actionlib_msgs/GoalStatus codes by name."""
SUCCEEDED = 3


def move_base_goal(pose: Pose) -> Any:
    """The ``MoveBaseGoal`` that drives to ``pose`` (a yaw as a quaternion about z)."""
    import math

    msgs = ros_module("move_base_msgs.msg")
    rospy = ros_module("rospy")
    goal = msgs.MoveBaseGoal()
    target = goal.target_pose
    target.header.frame_id = pose.frame
    target.header.stamp = rospy.Time.now()
    target.pose.position.x, target.pose.position.y = pose.x, pose.y
    target.pose.orientation.z = math.sin(pose.yaw / 2)
    target.pose.orientation.w = math.cos(pose.yaw / 2)
    return goal


def pose_of_message(msg: Any) -> Pose:
    """The planar pose of a ``PoseWithCovarianceStamped`` or ``PoseStamped`` (or a bare Pose)."""
    import math

    inner = getattr(msg, "pose", msg)
    pose = getattr(inner, "pose", inner)
    q = pose.orientation
    yaw = math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))
    frame = getattr(getattr(msg, "header", None), "frame_id", "") or "map"
    return Pose(x=pose.position.x, y=pose.position.y, yaw=yaw, frame=frame)


def pose_of_transform(msg: Any, frame: str) -> Pose:
    """The planar pose of a ``TransformStamped`` (its translation and rotation) in ``frame``."""
    import math

    t, q = msg.transform.translation, msg.transform.rotation
    yaw = math.atan2(2 * (q.w * q.z + q.x * q.y), 1 - 2 * (q.y * q.y + q.z * q.z))
    return Pose(x=t.x, y=t.y, yaw=yaw, frame=frame)


def goal_outcome(state: int, text: str, what: str, duration: float) -> Outcome:
    """The outcome of a finished goal (``what``: "navigation to kitchen", "pick apple"):
    succeeded, or failed with its state and the server's text."""
    if state == SUCCEEDED:
        return Outcome.success(duration=duration)
    name = GOAL_STATES.get(state, f"state {state}")
    why = f": {text}" if text else ""
    return Outcome.failure(f"{what} {name}{why}", duration=duration)
