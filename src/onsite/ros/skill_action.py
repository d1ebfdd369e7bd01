"""``onsite_msgs/SkillAction``: onsite's own action type (goal: a string argument; result:
success and a message), its whole message family built from text at run time, as genaction
would generate it for a catkin package, so no build is needed.

The simulated ROS robot serves pick and place with it; a real robot names its own action types
in its ``--ros-config`` file and the goal and result fields to use.
"""

from __future__ import annotations

from functools import cache
from typing import Any

from onsite.ros.runtime import ros_module

SKILL = "onsite_msgs/Skill"
SKILL_ACTION = f"{SKILL}Action"
GOAL = "string argument\n"
RESULT = "bool success\nstring message\n"
DEPENDENCIES = ("std_msgs/Header", "actionlib_msgs/GoalID", "actionlib_msgs/GoalStatus")
SEPARATOR = "\n" + "=" * 80 + "\n"


def action_family(name: str, goal: str, result: str, feedback: str = "") -> dict[str, str]:
    """The seven messages of action ``name`` (``Pkg/NameAction`` without ``Action``), as
    genaction writes them: ``actionlib/TestAction``'s shape."""
    base = name.split("/")[1]
    return {
        f"{base}Action": f"{base}ActionGoal action_goal\n{base}ActionResult action_result\n"
                         f"{base}ActionFeedback action_feedback\n",
        f"{base}ActionGoal": f"Header header\nactionlib_msgs/GoalID goal_id\n{base}Goal goal\n",
        f"{base}ActionResult": f"Header header\nactionlib_msgs/GoalStatus status\n"
                               f"{base}Result result\n",
        f"{base}ActionFeedback": f"Header header\nactionlib_msgs/GoalStatus status\n"
                                 f"{base}Feedback feedback\n",
        f"{base}Goal": goal, f"{base}Result": result, f"{base}Feedback": feedback,
    }


def build_action(name: str, goal: str, result: str, feedback: str = "") -> dict[str, type[Any]]:
    """Every class of action ``name`` (``pkg/Name``) by full type, md5s as genmsg computes them."""
    package = name.split("/")[0]
    family = action_family(name, goal, result, feedback)
    top, *rest = family
    sections = [family[top], *(f"MSG: {package}/{n}\n{family[n]}" for n in rest)]
    roslib = ros_module("roslib.message")
    for dep in DEPENDENCIES:
        own = roslib.get_message_class(dep)._full_text.split(SEPARATOR)[0]
        sections.append(f"MSG: {dep}\n{own}")
    built = ros_module("genpy.dynamic").generate_dynamic(f"{package}/{top}", SEPARATOR.join(sections))
    return dict(built)


@cache
def skill_action() -> dict[str, type[Any]]:
    """The ``onsite_msgs/SkillAction`` family by type name (``SkillAction``, ``SkillGoal``...)."""
    built = build_action(SKILL, GOAL, RESULT)
    return {full.split("/")[1]: cls for full, cls in built.items() if full.startswith("onsite_msgs/")}


def action_class(name: str) -> type[Any]:
    """The action class a config names: ``onsite_msgs/SkillAction`` or an installed one."""
    if name == SKILL_ACTION:
        return skill_action()["SkillAction"]
    found = ros_module("roslib.message").get_message_class(name)
    if not isinstance(found, type) or not hasattr(found(), "action_goal"):
        from onsite.errors import UsageError

        raise UsageError(f"unknown ROS action type {name!r}: install its package (pkg/NameAction)",
                         param="ros_config")
    return found
