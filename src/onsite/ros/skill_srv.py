"""``onsite_msgs/Skill``: onsite's own service type (a string argument in; success and a
message out), built from its text at run time, so no catkin build is needed.

The simulated ROS robot serves detection, pick and place with it; a real robot names its own
service types in its ``--ros-config`` file and the request and response fields to use.
"""

from __future__ import annotations

import hashlib
from functools import cache
from typing import Any

from onsite.ros.runtime import ros_module

SKILL_SRV = "onsite_msgs/Skill"
REQUEST = "string argument\n"
RESPONSE = "bool success\nstring message\n"


@cache
def skill_service() -> type[Any]:
    """The ``onsite_msgs/Skill`` service class (request ``argument``; response ``success``,
    ``message``), its md5 computed as genmsg computes a service's."""
    dynamic = ros_module("genpy.dynamic")
    request = dynamic.generate_dynamic(f"{SKILL_SRV}Request", REQUEST)[f"{SKILL_SRV}Request"]
    response = dynamic.generate_dynamic(f"{SKILL_SRV}Response", RESPONSE)[f"{SKILL_SRV}Response"]
    md5 = hashlib.md5((REQUEST.strip() + RESPONSE.strip()).encode()).hexdigest()
    request._md5sum = response._md5sum = md5
    return type("Skill", (), {"_type": SKILL_SRV, "_md5sum": md5, "_request_class": request,
                              "_response_class": response})


def service_class(name: str) -> type[Any]:
    """The service class a config names: ``onsite_msgs/Skill`` or any installed ``pkg/Srv``."""
    if name == SKILL_SRV:
        return skill_service()
    found = ros_module("roslib.message").get_service_class(name)
    if not isinstance(found, type):
        from onsite.errors import UsageError

        raise UsageError(f"unknown ROS service type {name!r}: install its package (pkg/Srv)",
                         param="ros_config")
    return found
