"""The ``--ros-config`` file: how onsite's four skills map to one ROS 1 robot's own interfaces.

YAML, checked strictly (a misspelt key is an error, not a silent default)::

    navigation: {action: /move_base, type: move_base_msgs/MoveBaseAction, timeout: 120}
    detection: {kind: service, name: /detect, type: my_msgs/Detect, request: label}
    # detection: {kind: topic, name: /detections, type: vision_msgs/Detection2DArray, min_score: 0.5}
    pick: {action: {name: /pick, type: my_msgs/GraspAction, goal: object}}
    place: {service: {name: /place, type: my_msgs/Grasp}}   # or the old flat service form
    pose: {topic: /amcl_pose}
    places: {kitchen: {x: 2.0, y: 3.5, yaw: 0.0}}
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal, TypeVar

import yaml
from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from onsite.core.skills import Pose, Skill
from onsite.errors import UsageError, first_problem
from onsite.knowledge import write_atomically
from onsite.limits import (
    Id,
    Period,
    Probability,
    Seconds,
    Timeout,
    check_shape,
    one_line,
    parse_yaml,
    read_text_file,
)
from onsite.site import MAX_CAPACITY

MAX_CONFIG_BYTES = 1_000_000
"""The largest ``--ros-config`` file read (a few hundred places fit in a few kilobytes)."""
MOVE_BASE: Literal["move_base_msgs/MoveBaseAction"] = "move_base_msgs/MoveBaseAction"
MAX_CLASSES = 10_000
"""The most class ids a detector's ``classes`` may name."""


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class Navigation(_Strict):
    """Navigation as a ``move_base`` action goal (a ``MoveBaseGoal`` at the place's pose)."""

    action: str = "/move_base"
    type: Literal["move_base_msgs/MoveBaseAction"] = MOVE_BASE
    timeout: Timeout = Field(default=300.0, description="seconds before the goal is cancelled")


DETECTION_TOPICS = ("std_msgs/String", "vision_msgs/Detection2DArray", "vision_msgs/Detection3DArray")
"""The message types a detections topic may carry (ROS 2's ``pkg/msg/Name`` forms are the same)."""
SKILL_TYPE = "onsite_msgs/Skill"


class SkillInterface(_Strict):
    """A skill as a service (request field <- the argument; success and message fields of the
    response) or, for detection, a topic whose first message after the call began is awaited:
    ``std_msgs/String`` (a JSON list or comma-separated labels) or a ``vision_msgs``
    ``Detection2DArray`` / ``Detection3DArray`` (each detection's best hypothesis, when its score
    is at least ``min_score``; its class id, or the label ``classes`` gives it)."""

    kind: Literal["service", "topic"] = "service"
    name: str
    type: str = SKILL_TYPE
    request: str = Field(default="argument",
                         description="request field given the argument ('': none, as std_srvs/Trigger)")
    success: str = Field(default="success", description="response field: bool, did it work")
    message: str = Field(default="message", description="response field: the reason it failed")
    timeout: Timeout = Field(default=60.0, description="seconds to wait for the answer")
    pose: str = Field(default="", description="request field (geometry_msgs/PoseStamped) given the "
                      "object's detected pose ('': none)")
    min_score: Probability = Field(default=0.5, description="vision_msgs: the least score detected")
    classes: dict[Id, Id] = Field(default_factory=dict, max_length=MAX_CLASSES,
                                  description="vision_msgs: class id -> label (else the id is the label)")

    @model_validator(mode="after")
    def _topic_type(self) -> SkillInterface:
        if self.kind == "topic" and self.topic_type not in DETECTION_TOPICS:
            raise ValueError(f"a detections topic's type is one of {', '.join(DETECTION_TOPICS)}, "
                             f"not {self.type}")
        return self

    @property
    def topic_type(self) -> str:
        """A detections topic's type in ROS 1's form (``std_msgs/String`` unless named)."""
        if self.type == SKILL_TYPE:
            return "std_msgs/String"
        return self.type.replace("/msg/", "/")


class ActionInterface(_Strict):
    """A skill as an action goal (goal field <- the argument); its end is the outcome: SUCCEEDED
    with the result's success field true succeeds, anything else fails with its reason."""

    name: str
    type: str = "onsite_msgs/SkillAction"
    goal: str = Field(default="argument",
                      description="goal field given the argument ('': none, a goal of the pose alone)")
    success: str = Field(default="success",
                         description="result field: bool, did it work (empty: SUCCEEDED is)")
    message: str = Field(default="message", description="result field: the reason it failed")
    timeout: Timeout = Field(default=60.0, description="seconds before the goal is cancelled")
    pose: str = Field(default="", description="goal field (geometry_msgs/PoseStamped) given the "
                      "object's detected pose ('': none)")


class Manipulation(_Strict):
    """Pick or place: an action or a service (the flat service form of older files still loads)."""

    action: ActionInterface | None = None
    service: SkillInterface | None = None

    @model_validator(mode="before")
    @classmethod
    def _flat_service(cls, data: Any) -> Any:
        """Read the older flat form (``{kind: service, name: ...}``) as ``{service: {...}}``."""
        if isinstance(data, dict) and not {"action", "service"} & set(data):
            return {"service": data}
        return data

    @model_validator(mode="after")
    def _one(self) -> Manipulation:
        if (self.action is None) == (self.service is None):
            raise ValueError("give exactly one of action or service")
        if self.service is not None and self.service.kind != "service":
            raise ValueError("kind must be service (a topic can only report detections)")
        return self

    @property
    def interface(self) -> ActionInterface | SkillInterface:
        """The action or the service."""
        found = self.action or self.service
        assert found is not None
        return found


class TfFrames(_Strict):
    """The robot's pose as tf's transform from the map's frame to the robot's base frame."""

    map: str = "map"
    base: str = "base_link"


class PoseSource(_Strict):
    """Where the robot's pose is read: a ``geometry_msgs/PoseWithCovarianceStamped`` topic, or
    tf (``tf: {map: map, base: base_link}``), looked up every liveness period."""

    topic: str = "/amcl_pose"
    tf: TfFrames | None = None


class RobotInterfaces(_Strict):
    """What a ROS 1 and a ROS 2 robot's configs share: the skills' interfaces, the pose's
    source, place poses and timing (each names its own navigation)."""

    detection: SkillInterface
    pick: Manipulation
    place: Manipulation
    pose: PoseSource = PoseSource()
    places: dict[str, Pose] = Field(default_factory=dict)
    connect_timeout: Timeout = Field(default=10.0, description="seconds to find each interface")
    liveness_period: Period = Field(default=0.5,
                                    description="seconds between liveness checks in a goal")
    capacity: int | None = Field(default=None, ge=1, le=MAX_CAPACITY, strict=True,
                                 description="objects the robot holds at once (default: the site's)")
    expected: dict[Skill, Seconds] = Field(default_factory=dict,
                                         description="wall seconds a skill is expected to take")

    def interface(self, skill: Skill) -> SkillInterface | ActionInterface:
        """The interface of detection, pick or place."""
        return {Skill.OBJECT_DETECTION: self.detection, Skill.PICK: self.pick.interface,
                Skill.PLACE: self.place.interface}[skill]


class RosConfig(RobotInterfaces):
    """One ROS 1 robot's interfaces, place poses and timing."""

    navigation: Navigation = Navigation()


Config = TypeVar("Config", bound=RobotInterfaces)


def load_ros_config(path: Path) -> RosConfig:
    """Read and check a ROS 1 robot's ``--ros-config`` file; any problem is one UsageError line."""
    return load_config(path, RosConfig)


def load_config(path: Path, model: type[Config]) -> Config:
    """Read and check a ``--ros-config`` file as ``model``; any problem is one UsageError line."""
    try:
        data = parse_yaml(read_text_file(path, "ROS config", MAX_CONFIG_BYTES), f"ROS config {path}")
        check_shape(data, f"ROS config {path}")
    except UsageError as err:
        raise UsageError(str(err), param="ros_config") from err
    if data is not None and not isinstance(data, dict):
        raise UsageError(f"ROS config {path}: expected a mapping at the top level",
                         param="ros_config")
    try:
        config = model.model_validate(data or {})
    except ValidationError as err:
        where, what = first_problem(err)
        raise UsageError(one_line(f"ROS config {path}: {where}: {what}"), param="ros_config") from err
    return config


def dump_ros_config(config: RobotInterfaces, path: Path) -> None:
    """Write ``config`` as a ``--ros-config`` YAML file, atomically: a process that waits for the
    file (a robot started beside the simulated one) never reads it half written."""
    data = config.model_dump(mode="json", exclude_none=True)
    write_atomically(path, yaml.safe_dump(data, sort_keys=False))
