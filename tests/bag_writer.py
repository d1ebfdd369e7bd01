"""Real rosbags (ROS 1 .bag, ROS 2 sqlite3 and MCAP folders) written from an observation log.

Session ``i`` is an utterance at ``10 i + 1`` s. Its pose is published 0.5 s before it, and a
decoy pose 0.5 s after it (the latest pose at or before the utterance is the session's); its
detections 0.3 s after it, its features 0.1 s before it; a decoy detection and features
message 5 s after it fall outside every session's +-2 s window.
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from pathlib import Path
from typing import Any

import numpy as np
from rosbags.rosbag1 import Writer as Writer1
from rosbags.rosbag2 import StoragePlugin
from rosbags.rosbag2 import Writer as Writer2
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from onsite.spatial_concepts import Observation

SECOND = 1_000_000_000
VISION = {  # vision_msgs 4 (ROS 2 Humble), as the bag embeds them
    "vision_msgs/msg/Detection2DArray": "std_msgs/Header header\nDetection2D[] detections",
    "vision_msgs/msg/Detection2D": "std_msgs/Header header\nObjectHypothesisWithPose[] results\n"
                                   "BoundingBox2D bbox\nstring id",
    "vision_msgs/msg/ObjectHypothesisWithPose": "ObjectHypothesis hypothesis\n"
                                                "geometry_msgs/PoseWithCovariance pose",
    "vision_msgs/msg/ObjectHypothesis": "string class_id\nfloat64 score",
    "vision_msgs/msg/BoundingBox2D": "Pose2D center\nfloat64 size_x\nfloat64 size_y",
    "vision_msgs/msg/Pose2D": "Point2D position\nfloat64 theta",
    "vision_msgs/msg/Point2D": "float64 x\nfloat64 y",
}
POSE_TYPES = {"amcl": "geometry_msgs/msg/PoseWithCovarianceStamped",
              "stamped": "geometry_msgs/msg/PoseStamped", "odometry": "nav_msgs/msg/Odometry"}
OBJECT_TYPES = {"json": "std_msgs/msg/String", "labels": "std_msgs/msg/String",
                "comma": "std_msgs/msg/String", "vision": "vision_msgs/msg/Detection2DArray"}


def utterance_log(observations: Sequence[Observation]) -> list[Observation]:
    """The JSONL log a bag of ``observations`` is equivalent to: each session's words as its
    ``utterance`` (the words-topic message)."""
    return [o.model_copy(update={"words": [], "utterance": said(o)}) for o in observations]


def said(o: Observation) -> str:
    """The words-topic text of a session."""
    return o.utterance if o.utterance is not None else " ".join(o.words)


def write_bag(path: Path, observations: Sequence[Observation], *, storage: str = "ros1",
              pose: str = "amcl", objects: str = "json") -> Path:
    """Write ``observations`` as a bag: ``storage`` ros1 (a .bag file), sqlite3 or mcap (a
    ROS 2 folder); topics /amcl_pose, /speech, /detections and (with features) /features."""
    writer = _Writer(path, storage)
    writer.topic("/amcl_pose", POSE_TYPES[pose])
    writer.topic("/speech", "std_msgs/msg/String")
    writer.topic("/detections", OBJECT_TYPES[objects])
    if any(o.features is not None for o in observations):
        writer.topic("/features", "std_msgs/msg/Float64MultiArray")
    for i, o in enumerate(observations):
        t = (10 * i + 1) * SECOND
        if o.features is not None:
            writer.write("/features", t - SECOND // 10, writer.features(o.features))
        writer.write("/amcl_pose", t - SECOND // 2, writer.pose(pose, o.x, o.y))
        writer.write("/speech", t, writer.string(said(o)))
        writer.write("/detections", t + 3 * SECOND // 10, writer.detections(objects, o.objects))
        writer.write("/amcl_pose", t + SECOND // 2, writer.pose(pose, o.x + 50.0, o.y - 50.0))
        writer.write("/detections", t + 5 * SECOND, writer.detections(objects, ["decoy"]))
        if o.features is not None:
            writer.write("/features", t + 5 * SECOND, writer.features([9.0] * len(o.features)))
    writer.close()
    return path


class _Writer:
    """One bag being written, with its typestore and connections."""

    def __init__(self, path: Path, storage: str):
        self.ros1 = storage == "ros1"
        self.ts = get_typestore(Stores.ROS1_NOETIC if self.ros1 else Stores.ROS2_HUMBLE)
        self.ts.register({k: v for name, text in VISION.items()
                          for k, v in get_types_from_msg(text, name).items()})
        plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
        self.bag: Any = Writer1(path) if self.ros1 else Writer2(path, version=9,
                                                                storage_plugin=plugin)
        self.bag.open()
        self.connections: dict[str, Any] = {}
        self.t = self.ts.types

    def topic(self, name: str, msgtype: str) -> None:
        self.connections[name] = self.bag.add_connection(name, msgtype, typestore=self.ts)

    def write(self, topic: str, t: int, msg: Any) -> None:
        conn = self.connections[topic]
        data = (self.ts.serialize_ros1 if self.ros1 else self.ts.serialize_cdr)(msg, conn.msgtype)
        self.bag.write(conn, t, data)

    def close(self) -> None:
        self.bag.close()

    def header(self) -> Any:
        stamp = self.t["builtin_interfaces/msg/Time"](sec=0, nanosec=0)
        if self.ros1:
            return self.t["std_msgs/msg/Header"](seq=0, stamp=stamp, frame_id="map")
        return self.t["std_msgs/msg/Header"](stamp=stamp, frame_id="map")

    def pose(self, kind: str, x: float, y: float) -> Any:
        t = self.t
        p = t["geometry_msgs/msg/Pose"](position=t["geometry_msgs/msg/Point"](x=x, y=y, z=0.0),
                                        orientation=t["geometry_msgs/msg/Quaternion"](
                                            x=0.0, y=0.0, z=0.0, w=1.0))
        if kind == "stamped":
            return t["geometry_msgs/msg/PoseStamped"](header=self.header(), pose=p)
        cov = t["geometry_msgs/msg/PoseWithCovariance"](pose=p, covariance=np.zeros(36))
        if kind == "amcl":
            return t["geometry_msgs/msg/PoseWithCovarianceStamped"](header=self.header(), pose=cov)
        vec = t["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0)
        twist = t["geometry_msgs/msg/TwistWithCovariance"](
            twist=t["geometry_msgs/msg/Twist"](linear=vec, angular=vec), covariance=np.zeros(36))
        return t["nav_msgs/msg/Odometry"](header=self.header(), child_frame_id="base_link",
                                          pose=cov, twist=twist)

    def string(self, text: str) -> Any:
        return self.t["std_msgs/msg/String"](data=text)

    def features(self, values: Sequence[float]) -> Any:
        layout = self.t["std_msgs/msg/MultiArrayLayout"](dim=[], data_offset=0)
        return self.t["std_msgs/msg/Float64MultiArray"](layout=layout,
                                                         data=np.array(values, dtype=np.float64))

    def detections(self, kind: str, labels: Sequence[str]) -> Any:
        if kind == "json":
            return self.string(json.dumps(list(labels)))
        if kind == "labels":
            return self.string(json.dumps([{"label": w, "score": 0.9} for w in labels]))
        if kind == "comma":
            return self.string(", ".join(labels))
        return self.t["vision_msgs/msg/Detection2DArray"](
            header=self.header(), detections=[self._detection(w) for w in labels])

    def _detection(self, label: str) -> Any:
        t = self.t
        pose = t["geometry_msgs/msg/Pose"](position=t["geometry_msgs/msg/Point"](x=0.0, y=0.0, z=0.0),
                                           orientation=t["geometry_msgs/msg/Quaternion"](
                                               x=0.0, y=0.0, z=0.0, w=1.0))
        cov = t["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=np.zeros(36))
        results = [t["vision_msgs/msg/ObjectHypothesisWithPose"](
            hypothesis=t["vision_msgs/msg/ObjectHypothesis"](class_id=c, score=s), pose=cov)
            for c, s in ((f"not_{label}", 0.2), (label, 0.7))]
        centre = t["vision_msgs/msg/Pose2D"](position=t["vision_msgs/msg/Point2D"](x=1.0, y=2.0),
                                             theta=0.0)
        box = t["vision_msgs/msg/BoundingBox2D"](center=centre, size_x=3.0, size_y=4.0)
        return t["vision_msgs/msg/Detection2D"](header=self.header(), results=results, bbox=box,
                                                id="")
