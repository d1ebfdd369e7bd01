"""``onsite learn --bag`` on ROS 2 bags (sqlite3 and MCAP) recorded from live rclpy topics: a
simulated ROS 2 robot driven to its places while a teacher says their names (``teach.py``)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from ros2proc import HERE, Ros2Domain

pytestmark = pytest.mark.xdist_group("ros2_bag")


@pytest.fixture(scope="module")
def bags(ros2: Ros2Domain) -> Path:
    """The teaching of a simulated robot1, recorded live: the folder of its two bags."""
    config = ros2.sim_robots({"robot1": 0.01})["robot1"]
    folder: Path = ros2.logs / "teaching"
    made = subprocess.run([sys.executable, str(HERE / "teach.py"), str(config), str(folder)],
                          capture_output=True, text=True, env=ros2.env, timeout=120)
    assert made.returncode == 0, made.stderr
    counts = json.loads(made.stdout)
    assert counts["/speech"] == 9 and counts["/robot1/amcl_pose"] > 9, counts
    return folder


@pytest.mark.parametrize("storage", ["sqlite3", "mcap"])
def test_a_bag_of_live_ros2_topics_teaches_the_robots_places(ros2: Ros2Domain, bags: Path,
                                                             storage: str) -> None:
    bag = bags / storage
    out = subprocess.run([sys.executable, "-m", "onsite", "learn", "--bag", str(bag), "--robot", "robot1",
                          "--pose-topic", "/robot1/amcl_pose", "--words-topic", "/speech",
                          "--objects-topic", "/robot1/detections", "--json", "--no-cache"],
                         capture_output=True, text=True, env=ros2.env, timeout=120)
    assert out.returncode == 0, out.stderr
    learned = json.loads(out.stdout)["robot1"]
    assert learned["source"]["observations"] == 9
    # the places were said in turn, three rounds: each place's sessions share a region, the
    # three places' regions differ (the poses came from the bag's amcl_pose at each word)
    regions = [s["region"] for s in learned["sessions"]]
    assert regions[0:3] == regions[3:6] == regions[6:9] and len(set(regions[0:3])) == 3, regions
    names = {p["name"] for p in learned["places"]}
    assert names <= {"entrance", "kitchen", "dining"} and names, names
