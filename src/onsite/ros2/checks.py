"""A ROS 2 robot's config checked against the types it names, each problem one UsageError line:
every type imports and is a service or an action, every named field exists with the right type."""

from __future__ import annotations

from typing import Any, Literal

from onsite.core.skills import Skill
from onsite.errors import UsageError
from onsite.ros.config import ActionInterface, SkillInterface
from onsite.ros2.config import Ros2Config, ros2_type
from onsite.ros2.runtime import interface

WANTED = {"request": "string", "goal": "string", "success": "boolean", "message": "string",
          "pose": "geometry_msgs/PoseStamped"}
"""The ROS 2 type each named field must have."""
NAV_FIELDS = (("Goal", "pose", "geometry_msgs/PoseStamped"), ("Goal", "behavior_tree", "string"),
              ("Result", "error_code", "uint16"), ("Result", "error_msg", "string"))


def fields_of(message: type[Any]) -> dict[str, str]:
    """A ROS 2 message class's fields and their types (``{'success': 'boolean', ...}``)."""
    return dict(message.get_fields_and_field_types())


def _field(where: str, message: type[Any], name: str, wanted: str, key: str) -> None:
    have = fields_of(message)
    if name not in have:
        listed = ", ".join(f"{n} ({t})" for n, t in have.items()) or "none"
        raise UsageError(f"ROS config: {where} has no field {name!r} for {key} (its fields: "
                         f"{listed}); name one of them", param="ros_config")
    if have[name] != wanted:
        raise UsageError(f"ROS config: {where}'s field {name!r} ({key}) is {have[name]}, not "
                         f"{wanted}; name a {wanted} field", param="ros_config")


def navigation_type(config: Ros2Config) -> type[Any]:
    """The ``NavigateToPose`` class, checked to have Nav2's goal and result fields."""
    action = interface(config.navigation.type)
    for part, name, wanted in NAV_FIELDS:
        _field(f"navigation: {config.navigation.type}.{part}", getattr(action, part), name, wanted, part)
    return action


def skill_type(skill: Skill, spec: SkillInterface | ActionInterface) -> type[Any]:
    """The service or action class of ``skill``'s interface, its named fields checked."""
    kind: Literal["srv", "action"] = "action" if isinstance(spec, ActionInterface) else "srv"
    name = ros2_type(spec.type, kind)
    found = interface(name)
    parts = ("Goal", "Result") if kind == "action" else ("Request", "Response")
    if not all(hasattr(found, p) for p in parts):
        raise UsageError(f"ROS config: {skill.value}: {name} is not a ROS 2 "
                         f"{'action' if kind == 'action' else 'service'} type", param="ros_config")
    given, answer = (getattr(found, p) for p in parts)
    named = ({"goal": spec.goal, "success": spec.success, "message": spec.message, "pose": spec.pose}
             if isinstance(spec, ActionInterface)
             else {"request": spec.request, "success": spec.success, "message": spec.message,
                   "pose": spec.pose})
    for key, field in named.items():
        if not field and key in ("request", "goal", "success", "pose", "message"):  # none given
            continue
        message = given if key in ("goal", "request", "pose") else answer
        _field(f"{skill.value}: {name}", message, field, WANTED[key], key)
    return found
