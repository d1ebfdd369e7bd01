"""A detections topic (``std_msgs/String``: a JSON list or comma-separated labels), its
messages kept with their arrival time so a call can await the first one after it began; the
ROS 1 subscription here, ROS 2's in ``onsite.ros2``."""

from __future__ import annotations

import asyncio
import threading
import time
from typing import Any

from onsite.ros.runtime import ros_module
from onsite.spatial_concepts.bag_messages import _labels_of_text as labels_of_text  # one parser


class LatestLabels:
    """The latest detections on ``topic`` and when they arrived (fed by ``on_message``)."""

    def __init__(self, topic: str):
        self.topic = topic
        self._lock = threading.Lock()
        self._latest: tuple[float, list[str]] = (0.0, [])

    def on_message(self, msg: Any) -> None:
        try:
            labels = labels_of_text(msg)
        except ValueError:
            return
        with self._lock:
            self._latest = (time.monotonic(), labels)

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
    """A ROS 1 subscription to the detections topic."""

    def __init__(self, topic: str):
        super().__init__(topic)
        rospy, std = ros_module("rospy"), ros_module("std_msgs.msg")
        self._sub = rospy.Subscriber(topic, std.String, self.on_message, queue_size=1)

    def unregister(self) -> None:
        self._sub.unregister()
