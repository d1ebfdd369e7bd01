"""A detections topic, its messages kept with their arrival time so a call can await the first
one after it began: ``std_msgs/String`` (a JSON list or comma-separated labels) or a
``vision_msgs`` ``Detection2DArray`` / ``Detection3DArray`` (a detector's standard output); the
ROS 1 subscription here, ROS 2's in ``onsite.ros2``."""

from __future__ import annotations

import asyncio
import math
import threading
import time
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from functools import partial
from typing import Any

from onsite.core.numbers import sound_pose
from onsite.ros.config import SkillInterface
from onsite.ros.runtime import ros_module
from onsite.spatial_concepts.bag_messages import MAX_LABELS, _bounded, _score, _string, _whole
from onsite.spatial_concepts.bag_messages import _labels_of_text as labels_of_text  # one parser


@dataclass(frozen=True)
class SeenPose:
    """Where a detector saw an object: its frame, position (m) and orientation (a quaternion)."""

    frame: str
    position: tuple[float, float, float]
    orientation: tuple[float, float, float, float]


Seen = tuple[str, SeenPose | None]
Parse = Callable[[Any], list[Seen]]


def labels_of_detections(msg: Any, min_score: float = 0.0,
                         classes: Mapping[str, str] | None = None) -> list[str]:
    """The label of every ``vision_msgs`` detection whose best hypothesis scores at least
    ``min_score`` (see ``seen_in_detections``)."""
    return [label for label, _ in seen_in_detections(msg, min_score, classes)]


def seen_in_detections(msg: Any, min_score: float = 0.0, classes: Mapping[str, str] | None = None,
                       posed: bool = False) -> list[Seen]:
    """Every ``vision_msgs`` detection whose best hypothesis scores at least ``min_score``: its
    class id (``class_id``; ``id`` before vision_msgs 4), or the label ``classes`` gives that id;
    with ``posed`` (a ``Detection3DArray``), the hypothesis's pose too. A score that is not
    finite is not taken; a message that is not a detections message is a ValueError."""
    seen: list[Seen] = []
    for detection in _bounded(msg.detections, MAX_LABELS, "detections"):
        scored = [(_score(r), r) for r in _bounded(detection.results, MAX_LABELS,
                                                   "hypotheses of a detection")]
        scored = [(score, r) for score, r in scored if math.isfinite(score)]
        if not scored:
            continue
        score, best = max(scored, key=lambda pair: pair[0])
        if score < min_score:
            continue
        hypothesis = getattr(best, "hypothesis", best)
        found = getattr(hypothesis, "class_id", None)
        name = (_string(found, "a class_id") if found is not None
                else str(_whole(getattr(hypothesis, "id", ""))))
        label = (classes or {}).get(name, name)
        if label:
            frame = str(detection.header.frame_id or msg.header.frame_id) if posed else ""
            seen.append((label, pose_seen(best.pose.pose, frame) if posed else None))
    return seen


def pose_seen(pose: Any, frame: str) -> SeenPose | None:
    """A ``geometry_msgs/Pose`` as a SeenPose, or None when a number is not finite, a position is
    beyond ``MAX_COORDINATE`` or the orientation is no rotation."""
    p, q = pose.position, pose.orientation
    position = (float(p.x), float(p.y), float(p.z))
    orientation = (float(q.x), float(q.y), float(q.z), float(q.w))
    return SeenPose(frame, position, orientation) if sound_pose(position, orientation) else None


def _texts(msg: Any) -> list[Seen]:
    return [(label, None) for label in labels_of_text(msg)]


def parser(spec: SkillInterface) -> Parse:
    """How the detections topic ``spec`` names is read: labels, and a Detection3D's pose."""
    if spec.topic_type == "std_msgs/String":
        return _texts
    return partial(seen_in_detections, min_score=spec.min_score, classes=spec.classes,
                   posed=spec.topic_type == "vision_msgs/Detection3DArray")


class LatestLabels:
    """The latest detections on ``topic`` and when they arrived (fed by ``on_message``)."""

    def __init__(self, topic: str, parse: Parse = _texts):
        self.topic, self.parse = topic, parse
        self._lock = threading.Lock()
        self._latest: tuple[float, list[str]] = (0.0, [])
        self.poses: dict[str, SeenPose] = {}
        """Where the latest message that saw each object with a pose saw it."""

    def on_message(self, msg: Any) -> None:
        try:
            seen = self.parse(msg)
        except (ValueError, AttributeError, TypeError):  # not the type's shape: not taken
            return
        with self._lock:
            self._latest = (time.monotonic(), [label for label, _ in seen])
            for label, pose in seen:
                if pose is not None and (label in self.poses or len(self.poses) < MAX_LABELS):
                    self.poses[label] = pose

    async def next_after(self, since: float, timeout: float, poll: float = 0.01) -> list[str] | None:
        """The labels of the first message that arrived after ``since`` (None: none in time)."""
        deadline = since + timeout
        while time.monotonic() < deadline:
            with self._lock:
                stamp, labels = self._latest
            if stamp > since:
                return labels
            await asyncio.sleep(poll)
        return None


class DetectionsTopic(LatestLabels):
    """A ROS 1 subscription to the detections topic ``spec`` names."""

    def __init__(self, spec: SkillInterface):
        super().__init__(spec.name, parser(spec))
        rospy = ros_module("rospy")
        self._sub = rospy.Subscriber(spec.name, topic_class(spec.topic_type), self.on_message,
                                     queue_size=1)

    def unregister(self) -> None:
        self._sub.unregister()


def topic_class(name: str) -> type[Any]:
    """The ROS 1 class of a detections topic's type: ``std_msgs/String``, else vision_msgs'."""
    if name == "std_msgs/String":
        return ros_module("std_msgs.msg").String  # type: ignore[no-any-return]
    from onsite.ros.vision_types import vision_message

    return vision_message(name)
