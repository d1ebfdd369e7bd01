"""The ``--ros-config`` file of a ROS 2 robot: the ROS 1 file's shape (``onsite.ros.config``) with
Nav2's ``NavigateToPose`` for navigation and ROS 2's type names::

    namespace: /robot1                 # relative names below resolve under it
    navigation: {action: navigate_to_pose, behavior_tree: '', timeout: 300}
    detection: {name: detect, type: std_srvs/srv/Trigger, request: '', success: success}
    pick: {action: {name: pick, type: onsite_msgs/action/Skill, goal: argument}}
    place: {service: {name: place, type: onsite_msgs/srv/Skill}}
    pose: {topic: amcl_pose}           # geometry_msgs/msg/PoseWithCovarianceStamped, or
    # pose: {tf: {map: map, base: base_link}}  # tf's map -> base_link from /tf and /tf_static
    places: {kitchen: {x: 2.0, y: 3.5, yaw: 0.0}}

A ROS 1 type name (``onsite_msgs/Skill``, ``pkg/NameAction``) is read as its ROS 2 form.
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

from pydantic import Field

from onsite.limits import Timeout
from onsite.ros.config import PoseSource, RobotInterfaces, TfFrames, _Strict, load_config

NAVIGATE_TO_POSE: Literal["nav2_msgs/action/NavigateToPose"] = "nav2_msgs/action/NavigateToPose"


class Nav2Navigation(_Strict):
    """Navigation as a Nav2 ``NavigateToPose`` goal at the place's pose."""

    action: str = "navigate_to_pose"
    type: Literal["nav2_msgs/action/NavigateToPose"] = NAVIGATE_TO_POSE
    behavior_tree: str = Field(default="", description="the goal's behavior tree ('': Nav2's default)")
    timeout: Timeout = Field(default=300.0, description="seconds before the goal is cancelled")


class Tf2Frames(TfFrames):
    """tf's transform from the map's frame to the robot's base frame, from tf's topics (a
    namespaced robot often remaps them: ``tf`` and ``tf_static`` under its namespace)."""

    topic: str = "/tf"
    static_topic: str = "/tf_static"


class Ros2PoseSource(PoseSource):
    """The pose topic (``geometry_msgs/msg/PoseWithCovarianceStamped``), or tf when ``tf`` is
    given: ``map -> base`` composed from ``/tf`` and ``/tf_static`` as they arrive."""

    tf: Tf2Frames | None = None  # a narrower kind of TfFrames


class Ros2Config(RobotInterfaces):
    """One ROS 2 robot's interfaces, place poses and timing."""

    namespace: str = Field(default="", description="the robot's namespace ('': none)")
    navigation: Nav2Navigation = Nav2Navigation()
    pose: Ros2PoseSource = Ros2PoseSource(topic="amcl_pose")


def load_ros2_config(path: Path) -> Ros2Config:
    """Read and check a ROS 2 robot's ``--ros-config`` file; any problem is one UsageError line."""
    return load_config(path, Ros2Config)


def ros2_type(name: str, kind: Literal["srv", "action"]) -> str:
    """``name`` in ROS 2's form: ``pkg/srv/Name`` for a service, ``pkg/action/Name`` for an
    action; ROS 1's ``pkg/Name`` and ``pkg/NameAction`` are read as those."""
    parts = name.split("/")
    if len(parts) != 2:
        return name
    package, leaf = parts
    if kind == "action" and leaf.endswith("Action") and leaf != "Action":
        leaf = leaf[: -len("Action")]
    return f"{package}/{kind}/{leaf}"
