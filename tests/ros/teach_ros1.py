"""Teach a simulated ROS 1 robot its places and record the teaching as a ROS 1 bag, from live
rospy topics: ``teach_ros1.py CONFIG BAG WORDS_JSON ROUNDS DWELL``.

Drives the robot (its ``move_base``) to each place WORDS_JSON names, ROUNDS times, stands there
DWELL seconds before and after saying the place's words on ``/speech``; every message of
``/speech``, the robot's ``amcl_pose`` and its ``detections`` (``std_msgs/String``) is kept as
received (serialized, its receive time) and written with ``rosbags``' ROS 1 writer. Prints the
number of messages written by topic.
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
from rosbags.rosbag1 import Writer
from rosbags.typesys import Stores, get_typestore

from helpers import write_in_order
from onsite.core.skills import Pose
from onsite.ros.navigation import move_base_goal
from onsite.ros.runtime import init_node, ros_module

TYPES = {"/speech": "std_msgs/msg/String", "amcl_pose": "geometry_msgs/msg/PoseWithCovarianceStamped",
         "detections": "std_msgs/msg/String"}


def main(config_path: Path, bag: Path, words: dict[str, str], rounds: int, dwell: float) -> dict[str, int]:
    config = yaml.safe_load(config_path.read_text())
    ns = config["navigation"]["action"].rsplit("/", 1)[0]
    init_node("onsite_teacher")
    rospy, actionlib = ros_module("rospy"), ros_module("actionlib")
    kept: list[tuple[str, int, bytes]] = []
    lock = threading.Lock()
    topics = {"/speech": "/speech", "amcl_pose": f"{ns}/amcl_pose", "detections": f"{ns}/detections"}

    def keep(topic: str) -> Any:
        def on(msg: Any) -> None:
            with lock:
                kept.append((topic, time.time_ns(), bytes(msg._buff)))
        return on
    subs = [rospy.Subscriber(t, rospy.AnyMsg, keep(t)) for t in topics.values()]
    speech = rospy.Publisher("/speech", ros_module("std_msgs.msg").String, queue_size=10)
    goals = actionlib.SimpleActionClient(config["navigation"]["action"],
                                         ros_module("move_base_msgs.msg").MoveBaseAction)
    assert goals.wait_for_server(rospy.Duration(20))
    while speech.get_num_connections() == 0:  # our own subscription to /speech is connected
        time.sleep(0.01)
    for _ in range(rounds):
        for place, said in words.items():
            goals.send_goal_and_wait(move_base_goal(Pose(**config["places"][place])))
            time.sleep(dwell)
            speech.publish(said)
            time.sleep(dwell)
    for sub in subs:
        sub.unregister()
    store = get_typestore(Stores.ROS1_NOETIC)
    with Writer(bag) as writer:
        return write_in_order(writer, topics, TYPES, store, kept)


if __name__ == "__main__":
    print(json.dumps(main(Path(sys.argv[1]), Path(sys.argv[2]), json.loads(sys.argv[3]),
                          int(sys.argv[4]), float(sys.argv[5]))))
