"""The ``--ros-config`` file: how onsite's four skills map to one ROS 1 robot's own interfaces.

YAML, checked strictly (a misspelt key is an error, not a silent default)::

    navigation: {action: /move_base, type: move_base_msgs/MoveBaseAction, timeout: 120}
    detection: {kind: service, name: /detect, type: my_msgs/Detect, request: label}
    pick: {kind: service, name: /pick, type: my_msgs/Grasp}
    place: {kind: service, name: /place, type: my_msgs/Grasp}
    pose: {topic: /amcl_pose}
    places: {kitchen: {x: 2.0, y: 3.5, yaw: 0.0}}
"""

from __future__ import annotations

from pathlib import Path
from typing import Literal

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError

from onsite.core.skills import Pose, Skill
from onsite.errors import UsageError, first_problem

MOVE_BASE: Literal["move_base_msgs/MoveBaseAction"] = "move_base_msgs/MoveBaseAction"


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Navigation(_Strict):
    """Navigation as a ``move_base`` action goal (a ``MoveBaseGoal`` at the place's pose)."""

    action: str = "/move_base"
    type: Literal["move_base_msgs/MoveBaseAction"] = MOVE_BASE
    timeout: float = Field(default=300.0, gt=0, description="seconds before the goal is cancelled")


class SkillInterface(_Strict):
    """A skill as a service (request field <- the argument; success and message fields of the
    response) or, for detection, a topic of detected labels (a ``std_msgs/String`` holding a
    JSON list or comma-separated labels) whose first message after the call is awaited."""

    kind: Literal["service", "topic"] = "service"
    name: str
    type: str = "onsite_msgs/Skill"
    request: str = Field(default="argument", description="request field given the argument")
    success: str = Field(default="success", description="response field: bool, did it work")
    message: str = Field(default="message", description="response field: the reason it failed")
    timeout: float = Field(default=60.0, gt=0, description="seconds to wait for the answer")


class PoseSource(_Strict):
    """Where the robot's pose is read: a ``geometry_msgs/PoseWithCovarianceStamped`` topic."""

    topic: str = "/amcl_pose"


class RosConfig(_Strict):
    """One robot's ROS interfaces, place poses and timing."""

    navigation: Navigation = Navigation()
    detection: SkillInterface
    pick: SkillInterface
    place: SkillInterface
    pose: PoseSource = PoseSource()
    places: dict[str, Pose] = Field(default_factory=dict)
    connect_timeout: float = Field(default=10.0, gt=0, description="seconds to find each interface")
    liveness_period: float = Field(default=0.5, gt=0,
                                   description="seconds between master and node checks in a goal")
    expected: dict[Skill, float] = Field(default_factory=dict,
                                         description="wall seconds a skill is expected to take")

    def interface(self, skill: Skill) -> SkillInterface:
        """The interface of detection, pick or place."""
        return {Skill.OBJECT_DETECTION: self.detection, Skill.PICK: self.pick,
                Skill.PLACE: self.place}[skill]


def load_ros_config(path: Path) -> RosConfig:
    """Read and check a ``--ros-config`` file; any problem is one UsageError line."""
    try:
        data = yaml.safe_load(path.read_text(encoding="utf-8"))
    except (OSError, yaml.YAMLError) as err:
        raise UsageError(f"cannot read ROS config {path}: {err}", param="ros_config") from err
    if data is not None and not isinstance(data, dict):
        raise UsageError(f"ROS config {path}: expected a mapping at the top level",
                         param="ros_config")
    try:
        config = RosConfig.model_validate(data or {})
    except ValidationError as err:
        where, what = first_problem(err)
        raise UsageError(f"ROS config {path}: {where}: {what}", param="ros_config") from err
    for skill in (Skill.PICK, Skill.PLACE):
        if config.interface(skill).kind != "service":
            raise UsageError(f"ROS config {path}: {skill.value}: kind must be service (a topic"
                             " can only report detections)",
                             param="ros_config")
    return config


def dump_ros_config(config: RosConfig, path: Path) -> None:
    """Write ``config`` as a ``--ros-config`` YAML file."""
    data = config.model_dump(mode="json")
    path.write_text(yaml.safe_dump(data, sort_keys=False), encoding="utf-8")
