"""onsite's ROS 1 message family as a package folder (``onsite_msgs``: ``package.xml``, the
``Skill`` service, the ``Skill`` action and its seven generated messages), so that ROS's own
tools see the types onsite builds at run time: with the folder on ``ROS_PACKAGE_PATH``,
``rossrv show onsite_msgs/Skill``, ``rosservice call`` and ``rostopic echo`` work. Nothing is
compiled: the texts are those onsite's types are built from, so their md5 sums agree."""

from __future__ import annotations

from pathlib import Path

from onsite.files import write_atomic
from onsite.ros.skill_action import GOAL, RESULT, SKILL, action_family
from onsite.ros.skill_srv import REQUEST, RESPONSE

PACKAGE = SKILL.split("/")[0]
PACKAGE_XML = f"""<?xml version="1.0"?>
<package format="2">
  <name>{PACKAGE}</name>
  <version>1.0.0</version>
  <description>onsite's skill service and action: a string argument in; success and a message
  out.</description>
  <maintainer email="onsite@example.org">onsite</maintainer>
  <license>MIT</license>
  <buildtool_depend>catkin</buildtool_depend>
  <depend>std_msgs</depend>
  <depend>actionlib_msgs</depend>
</package>
"""


def package_files() -> dict[str, str]:
    """Each file of the package by its path inside the package folder."""
    base = SKILL.split("/")[1]
    messages = {f"msg/{name}.msg": text
                for name, text in action_family(SKILL, GOAL, RESULT).items()}
    return {"package.xml": PACKAGE_XML, f"srv/{base}.srv": f"{REQUEST}---\n{RESPONSE}",
            f"action/{base}.action": f"{GOAL}---\n{RESULT}---\n", **messages}


def write_msgs_package(folder: Path) -> Path:
    """Write the ``onsite_msgs`` package into ``folder`` (made if missing); its path."""
    package = folder / PACKAGE
    for name, text in package_files().items():
        path = package / name
        path.parent.mkdir(parents=True, exist_ok=True)
        write_atomic(path, text, "message package file", "out")
    return package
