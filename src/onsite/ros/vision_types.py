"""``vision_msgs`` detections on ROS 1 without a catkin build: ``Detection2DArray`` and
``Detection3DArray`` built at run time from Noetic's definitions (``idl/vision_msgs``, copied
unchanged, so their md5 sums are a real detector's), with genpy as onsite's own types are; the
installed package is used when ROS has it.
"""

from __future__ import annotations

from functools import cache
from pathlib import Path
from typing import Any

from onsite.errors import UsageError
from onsite.ros.runtime import ros_module
from onsite.ros.skill_action import SEPARATOR

IDL = Path(__file__).parent / "idl"
PRIMITIVES = {"bool", "byte", "char", "int8", "uint8", "int16", "uint16", "int32", "uint32",
              "int64", "uint64", "float32", "float64", "string", "time", "duration"}


def own_text(full: str) -> str | None:
    """The definition onsite ships for ``pkg/Name``, or None."""
    package, name = full.split("/")
    path = IDL / package / "msg" / f"{name}.msg"
    return path.read_text(encoding="utf-8") if path.is_file() else None


def field_types(text: str, package: str) -> list[str]:
    """The message types a definition's fields name (``Header`` is ``std_msgs/Header``; a bare
    name is of ``package``), constants and primitives left out."""
    found = []
    for line in text.splitlines():
        words = line.split("#", 1)[0].split()
        if len(words) < 2 or "=" in line.split("#", 1)[0]:
            continue
        kind = words[0].split("[", 1)[0]
        if kind in PRIMITIVES:
            continue
        found.append("std_msgs/Header" if kind == "Header" else kind if "/" in kind else f"{package}/{kind}")
    return found


def concatenated(top: str) -> str:
    """``top``'s definition and every one it depends on, as ``gendeps --cat`` writes them: onsite's
    own text where it ships one, else the installed message's."""
    roslib = ros_module("roslib.message")
    sections, seen, todo = [], set(), [top]
    while todo:
        full = todo.pop(0)
        if full in seen:
            continue
        seen.add(full)
        text = own_text(full)
        if text is None:
            installed = roslib.get_message_class(full)
            if not hasattr(installed, "_full_text"):  # absent, or ROS 2's of the same name
                raise UsageError(f"ROS message {full} is not installed (vision_msgs needs it)")
            text = installed._full_text.split(SEPARATOR)[0]
        sections.append(text if full == top else f"MSG: {full}\n{text}")
        todo += field_types(text, full.split("/")[0])
    return SEPARATOR.join(sections)


TOPS = ("vision_msgs/Detection2DArray", "vision_msgs/Detection3DArray")


@cache
def _built(top: str) -> dict[str, type[Any]]:
    """Every class of ``top``'s family, built with genpy from the definitions."""
    return dict(ros_module("genpy.dynamic").generate_dynamic(top, concatenated(top)))


@cache
def vision_message(name: str) -> type[Any]:
    """The class of ``vision_msgs/Detection2DArray``, ``Detection3DArray`` or one of their parts
    (``vision_msgs/Detection2D``, ``vision_msgs/ObjectHypothesisWithPose``...): ROS's own when
    installed, else built from Noetic's definitions."""
    installed = ros_module("roslib.message").get_message_class(name)
    if isinstance(installed, type) and hasattr(installed, "_md5sum"):  # ROS 1's, not ROS 2's
        return installed
    for top in TOPS:
        family = _built(top)
        if name in family:
            return family[name]
    raise UsageError(f"{name} is not a vision_msgs detection type onsite knows ({', '.join(TOPS)})")
