"""Which way a robot faces: the direction of its travel, kept while it stands still.

A robot faces +x (yaw 0) until it first moves; while it moves it faces along its path, and
when it stops it keeps the heading it arrived with (a robot does not spin back when idle).
"""

from __future__ import annotations

import math
from itertools import pairwise

from onsite.viz.motion import Keyframe
from onsite.viz.sdk import messages as fg

STILL = 1e-9
"""Metres below which two keyframes are one spot (no direction between them)."""


def heading(frames: list[Keyframe], t: float) -> float:
    """The yaw (radians, about z, 0 = +x) at time ``t``: the direction of the last move that
    began by ``t`` (the one in progress, else the one it arrived with)."""
    yaw = 0.0
    for a, b in pairwise(frames):
        if a.t > t:
            break
        if math.hypot(b.x - a.x, b.y - a.y) > STILL:
            yaw = math.atan2(b.y - a.y, b.x - a.x)
    return yaw


def yaw_quaternion(yaw: float) -> fg.Quaternion:
    """The rotation by ``yaw`` about z."""
    return fg.Quaternion(x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2))
