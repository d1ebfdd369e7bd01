"""What onsite takes from a bag's messages: a position, an utterance, object labels, features.

Each topic's message type picks its reader: poses from ``geometry_msgs/PoseWithCovarianceStamped``
(``/amcl_pose``), ``geometry_msgs/PoseStamped`` or ``nav_msgs/Odometry``; words from
``std_msgs/String``; detections from ``std_msgs/String`` holding JSON (a list of labels, or of
``{"label": ...}``) or comma-separated labels, or from ``vision_msgs/Detection2DArray`` and
``Detection3DArray`` (each detection's best hypothesis); features from ``std_msgs/Float32MultiArray``
or ``Float64MultiArray``.
"""

from __future__ import annotations

import json
from collections.abc import Callable
from typing import Any

from onsite.errors import UsageError

Reader = Callable[[Any], Any]


def _pose_of_covariance(msg: Any) -> tuple[float, float]:
    """x, y of a pose with covariance (``PoseWithCovarianceStamped``, ``Odometry``)."""
    return float(msg.pose.pose.position.x), float(msg.pose.pose.position.y)


def _pose_of_stamped(msg: Any) -> tuple[float, float]:
    """x, y of a ``PoseStamped``."""
    return float(msg.pose.position.x), float(msg.pose.position.y)


def _text(msg: Any) -> str:
    """The text of a ``std_msgs/String``."""
    return str(msg.data)


def _labels_of_text(msg: Any) -> list[str]:
    """Labels a ``std_msgs/String`` holds: a JSON list (of labels or ``{"label": ...}``), or
    comma-separated labels."""
    text = str(msg.data).strip()
    if not text.startswith("["):
        return [w.strip() for w in text.split(",") if w.strip()]
    try:
        items = json.loads(text)
    except json.JSONDecodeError as err:
        raise ValueError(f"not valid JSON ({err.msg} at column {err.colno})") from None
    labels = [i.get("label") if isinstance(i, dict) else i for i in items]
    strings = [w for w in labels if isinstance(w, str)]
    if not isinstance(items, list) or len(strings) != len(labels):
        raise ValueError('a JSON detection list holds labels or {"label": ...} objects')
    return [w for w in strings if w.strip()]


def _labels_of_detections(msg: Any) -> list[str]:
    """One label per ``vision_msgs`` detection: its best-scoring hypothesis's class."""
    labels = []
    for detection in msg.detections:
        if not detection.results:
            continue
        best = max(detection.results, key=_score)
        hypothesis = getattr(best, "hypothesis", best)
        label = getattr(hypothesis, "class_id", None)
        labels.append(str(getattr(hypothesis, "id", "")) if label is None else str(label))
    return [w for w in labels if w]


def _score(result: Any) -> float:
    """A hypothesis's score (``results[i].hypothesis.score``, or ``.score`` before vision_msgs 4)."""
    return float(getattr(getattr(result, "hypothesis", result), "score", 0.0))


def _features(msg: Any) -> list[float]:
    """The values of a ``Float32MultiArray`` or ``Float64MultiArray``."""
    return [float(v) for v in msg.data]


POSES: dict[str, Reader] = {
    "geometry_msgs/msg/PoseWithCovarianceStamped": _pose_of_covariance,
    "nav_msgs/msg/Odometry": _pose_of_covariance,
    "geometry_msgs/msg/PoseStamped": _pose_of_stamped,
}
WORDS: dict[str, Reader] = {"std_msgs/msg/String": _text}
OBJECTS: dict[str, Reader] = {
    "std_msgs/msg/String": _labels_of_text,
    "vision_msgs/msg/Detection2DArray": _labels_of_detections,
    "vision_msgs/msg/Detection3DArray": _labels_of_detections,
}
FEATURES: dict[str, Reader] = {
    "std_msgs/msg/Float32MultiArray": _features,
    "std_msgs/msg/Float64MultiArray": _features,
}
READERS = {"pose_topic": POSES, "words_topic": WORDS, "objects_topic": OBJECTS,
           "features_topic": FEATURES}


def reader_for(param: str, topic: str, msgtype: str | None) -> Reader:
    """The reader of ``topic``'s messages, or a UsageError naming the types it could have."""
    readers = READERS[param]
    if msgtype in readers:
        return readers[msgtype]
    kinds = ", ".join(t.replace("/msg/", "/") for t in readers)
    raise UsageError(f"topic {topic} has type {short_type(msgtype)}; use one of {kinds}", param=param)


def short_type(msgtype: str | None) -> str:
    """A message type as ROS 1 spells it (``std_msgs/String``), or "mixed types" (a topic
    recorded with several)."""
    return "mixed types" if msgtype is None else msgtype.replace("/msg/", "/")
