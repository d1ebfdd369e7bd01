"""A ROS 1 robot on its own terms, end to end on a real roscore: taught its places by voice with
its own words (a bag recorded from live topics), served with no scenario, its map, its pose from
tf (tf2_ros) and its detector's vision_msgs; a request naming a taught place is fetched.

The simulated ROS robot is the real robot here: only it knows where things are.
"""

from __future__ import annotations

import asyncio
import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from fleetproc import make_fleet
from rosproc import RosMaster, end, ros_env, wait_for_file
from test_fleet_ros import _robots_live

from helpers import house_map
from onsite.scenario import load_scenario

pytestmark = pytest.mark.filterwarnings("ignore:notifyAll:DeprecationWarning")  # rospy's own
HERE = Path(__file__).parent
WORDS = {"entrance": "the hall", "kitchen": "the galley", "living_room": "the lounge"}
"""What the teacher calls the robot's places (not the words of any scenario)."""
SCALE = 0.02


def test_a_ros1_robot_taught_in_its_own_words_fetches_from_the_galley(
        master: RosMaster, sure_house: Path, tmp_path: Path) -> None:
    config = tmp_path / "robot1.yaml"
    sim = master.sim_robot("robot1", SCALE, config, "--scenario", str(sure_house), "--detection", "vision")
    fleet = make_fleet(tmp_path, "own1" + tmp_path.name[-8:].replace("_", ""))
    fleet.env.update(ros_env(master.port))
    try:
        wait_for_file(config, sim)
        # three rounds, standing 0.6 s at each place before and after its word (the window is 0.5 s)
        taught = subprocess.run([sys.executable, str(HERE / "teach_ros1.py"), str(config),
                                 str(tmp_path / "teaching.bag"), json.dumps(WORDS), "3", "0.6"],
                                capture_output=True, text=True, env=fleet.env, timeout=120)
        assert taught.returncode == 0, taught.stderr
        assert json.loads(taught.stdout)["/speech"] == 9
        own = yaml.safe_load(config.read_text())
        own["pose"] = {"tf": {"map": "map", "base": "robot1/base_link"}}
        own["places"] = {}  # no place poses of a scenario's: the robot's own knowledge gives them
        (tmp_path / "own.yaml").write_text(yaml.safe_dump(own))
        site = load_scenario(str(sure_house)).site
        rooms = [rect for r in site.zones["1F"].rooms if (rect := site.rooms[r].rect) is not None]
        fleet.start("robot1", "robot", "serve", "--robot", "robot1", "--fleet-name", fleet.name,
                    "--listen", fleet.endpoint, "--bag", str(tmp_path / "teaching.bag"),
                    "--pose-topic", "/robot1/amcl_pose", "--words-topic", "/speech",
                    "--objects-topic", "/robot1/detections", "--window", "0.5", "--backend", "ros1",
                    "--ros-config", str(tmp_path / "own.yaml"), "--map", str(house_map(tmp_path, rooms)))
        asyncio.run(_robots_live(fleet, ("robot1",)))
        out = subprocess.run([sys.executable, "-m", "onsite", "run", "Bring an apple from the galley to "
                              "the hall", "--planner", "grounded", "--fleet", "--connect", fleet.endpoint,
                              "--fleet-name", fleet.name, "--wait-robots", "robot1", "--json"],
                             capture_output=True, text=True, env=fleet.env, timeout=120)
        assert out.returncode == 0, out.stderr
        result = json.loads(out.stdout)
        assert result["delivered"] == ["apple"], result["results"]
        steps = [(s["skill"], s["argument"]) for s in result["robots"]["robot1"]["steps"]]
        assert steps == [("navigation", "galley"), ("object_detection", "apple"), ("pick", "apple"),
                         ("navigation", "hall"), ("place", "hall")], steps
    finally:
        fleet.stop()
        end([sim])
