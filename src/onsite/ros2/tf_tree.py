"""tf on ROS 2 without ``tf2_ros``: the transforms heard on ``/tf`` and ``/tf_static``
(``tf2_msgs/msg/TFMessage``), the latest per child frame, and one frame's pose in another composed
through their common root (``map -> odom -> base_link`` as tf2 would give it).

Kilted's wheels carry no ``tf2_ros``; ``tf2_msgs`` is built with the other interfaces (``onsite
ros2 setup``) or comes from a sourced ROS 2. Transforms are untrusted input: a non-finite or
out-of-range one, or one that would close a loop, is not taken.
"""

from __future__ import annotations

import threading
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from onsite.core.numbers import sound_pose
from onsite.core.skills import Pose

MAX_FRAMES = 1_000
"""Frames a tree keeps; a publisher's further frames are not taken."""


@dataclass(frozen=True)
class Link:
    """A child frame's transform from its parent: translation (m) and rotation."""

    parent: str
    translation: np.ndarray
    rotation: Rotation


def frame_name(name: str) -> str:
    """A frame id as tf2 compares them (without a leading slash)."""
    return name.lstrip("/")


class TfTree:
    """The latest transform of every child frame, fed by ``on_message`` from any thread."""

    def __init__(self) -> None:
        self._links: dict[str, Link] = {}
        self._lock = threading.Lock()

    def on_message(self, msg: Any) -> None:
        """Take each transform of a ``TFMessage`` that is sound (see ``link_of``)."""
        for stamped in msg.transforms:
            made = link_of(stamped)
            if made is None:
                continue
            child, link = made
            with self._lock:
                if (child in self._links or len(self._links) < MAX_FRAMES) and \
                        not self._would_loop(child, link.parent):
                    self._links[child] = link

    def _would_loop(self, child: str, parent: str) -> bool:
        """Whether ``parent`` is ``child`` or below it (a loop tf2 would refuse too)."""
        frame, seen = parent, 0
        while frame in self._links and seen <= len(self._links):
            if frame == child:
                return True
            frame, seen = self._links[frame].parent, seen + 1
        return frame == child

    def _to_root(self, frame: str) -> tuple[str, np.ndarray, Rotation]:
        """The root above ``frame`` and ``frame``'s transform in it."""
        translation, rotation = np.zeros(3), Rotation.identity()
        while frame in self._links:
            link = self._links[frame]
            translation = link.rotation.apply(translation) + link.translation
            rotation = link.rotation * rotation
            frame = link.parent
        return frame, translation, rotation

    def pose(self, target: str, source: str) -> Pose | None:
        """``source``'s pose (planar) in ``target``'s frame; None until they are connected."""
        target, source = frame_name(target), frame_name(source)
        with self._lock:
            root_t, at_t, rot_t = self._to_root(target)
            root_s, at_s, rot_s = self._to_root(source)
        if root_t != root_s:
            return None
        inverse = rot_t.inv()
        x, y, _ = inverse.apply(at_s - at_t)
        yaw = float((inverse * rot_s).as_euler("zyx")[0])
        return Pose(x=float(x), y=float(y), yaw=yaw, frame=target)


def link_of(stamped: Any) -> tuple[str, Link] | None:
    """A ``TransformStamped`` as (child, link), or None when it is not sound: empty or equal
    frames, a coordinate that is not finite or beyond ``MAX_COORDINATE``, a zero quaternion."""
    parent, child = frame_name(str(stamped.header.frame_id)), frame_name(str(stamped.child_frame_id))
    t, q = stamped.transform.translation, stamped.transform.rotation
    moved = [float(t.x), float(t.y), float(t.z)]
    turn = [float(q.x), float(q.y), float(q.z), float(q.w)]
    if not parent or not child or parent == child or not sound_pose(tuple(moved), tuple(turn)):
        return None
    return child, Link(parent, np.array(moved), Rotation.from_quat(turn))
