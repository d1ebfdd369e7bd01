"""Teach a simulated ROS 2 robot its places and record the teaching as a ROS 2 bag, from live
rclpy topics: ``teach.py CONFIG FOLDER [WORDS_JSON [ROUNDS [DWELL]]]``, one bag of each storage
(``FOLDER/sqlite3``, ``FOLDER/mcap``).

Drives the robot (its ``NavigateToPose`` server) to each place WORDS_JSON names (else three
places of its config), ROUNDS times (3), and says there the words WORDS_JSON gives the place
(``{"kitchen": "the galley"}``; else its name) on ``/speech``; every message of ``/speech``,
the robot's pose topic and its detections topics (``std_msgs/msg/String`` and the detector's
``vision_msgs/msg/Detection3DArray``) is kept as received (raw CDR, its receive time) and
written with ``rosbags``' writer. Prints the number of messages written by topic (in each bag).
"""

from __future__ import annotations

import json
import sys
import threading
import time
from pathlib import Path
from typing import Any

import yaml

sys.path.insert(0, str(Path(__file__).parents[1]))  # tests/, for helpers
from rosbags.rosbag2 import StoragePlugin, Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from helpers import write_in_order
from onsite.ros2.backend import set_pose
from onsite.ros2.runtime import interface, node, shutdown

PLACES = ("entrance", "kitchen", "dining")
TYPES = {"/speech": "std_msgs/msg/String", "amcl_pose": "geometry_msgs/msg/PoseWithCovarianceStamped",
         "detections": "std_msgs/msg/String", "detected_objects": "vision_msgs/msg/Detection3DArray"}


def vision_types() -> dict[str, Any]:
    """vision_msgs' types for the bag writer, from the definitions onsite builds."""
    import onsite.ros2

    types: dict[str, Any] = {}
    for path in (Path(onsite.ros2.__file__).parent / "idl" / "vision_msgs" / "msg").glob("*.msg"):
        types.update(get_types_from_msg(path.read_text(encoding="utf-8"), f"vision_msgs/msg/{path.stem}"))
    return types


DWELL = 0.2
"""Seconds the teacher stands at a place before and after saying its name (the bag reader's
``--window`` should be shorter: what the robot saw there, not on the way)."""


def main(config_path: Path, folder: Path, words: dict[str, str], rounds: int = 3,
         dwell: float = DWELL) -> dict[str, int]:
    from rclpy.action.client import ActionClient
    from rclpy.qos import qos_profile_sensor_data

    from onsite.core.skills import Pose

    config = yaml.safe_load(config_path.read_text())
    ns = config["namespace"]
    made = node("onsite_teacher")
    kept: list[tuple[str, int, bytes]] = []
    lock = threading.Lock()
    topics = {"/speech": "/speech", "amcl_pose": f"{ns}/amcl_pose", "detections": f"{ns}/detections",
              "detected_objects": f"{ns}/detected_objects"}

    def keep(topic: str) -> Any:
        def on(raw: bytes) -> None:
            with lock:
                kept.append((topic, time.time_ns(), raw))
        return on
    for key, topic in topics.items():  # every word kept (reliable); poses and detections as sensors
        qos = 10 if key == "/speech" else qos_profile_sensor_data
        made.create_subscription(interface(TYPES[key]), topic, keep(topic), qos, raw=True)
    speech = made.create_publisher(interface("std_msgs/msg/String"), "/speech", 10)
    goals: Any = ActionClient(made, interface("nav2_msgs/action/NavigateToPose"), f"{ns}/navigate_to_pose")
    assert goals.wait_for_server(timeout_sec=20)
    until = time.monotonic() + 20
    while speech.get_subscription_count() < 1 and time.monotonic() < until:  # our own, matched
        time.sleep(0.01)
    time.sleep(0.5)  # the sensor topics' subscriptions matched (discovery) before the first word
    for _ in range(rounds):
        for place in list(words) or PLACES:
            where = config["places"][place]
            goal = interface("nav2_msgs/action/NavigateToPose").Goal()
            set_pose(goal.pose, Pose(**where), made.get_clock().now().to_msg())
            handle = goals.send_goal_async(goal)
            while not handle.done():
                time.sleep(0.01)
            result = handle.result().get_result_async()
            while not result.done():
                time.sleep(0.01)
            time.sleep(dwell)  # stands there a moment before the word, and after it
            said = interface("std_msgs/msg/String")()
            said.data = words.get(place, place)
            speech.publish(said)
            time.sleep(max(dwell, 0.2))  # the pose and detections around the word are recorded
    shutdown()
    store = get_typestore(Stores.ROS2_KILTED)
    store.register(vision_types())
    counts: dict[str, int] = {}
    for name, plugin in (("sqlite3", StoragePlugin.SQLITE3), ("mcap", StoragePlugin.MCAP)):
        with Writer(folder / name, version=9, storage_plugin=plugin) as writer:
            counts = write_in_order(writer, topics, TYPES, store, kept)
    return counts


if __name__ == "__main__":
    print(json.dumps(main(Path(sys.argv[1]), Path(sys.argv[2]),
                          json.loads(sys.argv[3]) if len(sys.argv) > 3 else {},
                          int(sys.argv[4]) if len(sys.argv) > 4 else 3,
                          float(sys.argv[5]) if len(sys.argv) > 5 else DWELL)))
