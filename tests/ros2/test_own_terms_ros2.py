"""A ROS 2 robot on its own terms, end to end over real DDS: taught its places by voice with its
own words (a bag recorded from live topics), served with no scenario, its map, its pose from tf
and its detector's vision_msgs; a request naming a taught place is fetched and delivered.

The simulated ROS 2 robot is the real robot here: only it knows where things are.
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
from ros2proc import HERE, Ros2Domain
from test_fleet_ros2 import _robots_live

from helpers import house_map

pytestmark = pytest.mark.xdist_group("ros2_own_terms")
WORDS = {"entrance": "the hall", "kitchen": "the galley", "living_room": "the lounge"}
"""What the teacher calls the robot's places (not the words of any scenario)."""
SCALE = 0.02
"""Drives of a fraction of a second (the demo over ROS 2 runs at 0.1: test_fleet_ros2)."""


def test_a_robot_taught_in_its_own_words_fetches_from_the_place_it_calls_the_galley(
        ros2: Ros2Domain, sure_house: Path, tmp_path: Path) -> None:
    from onsite.scenario import load_scenario

    config = ros2.sim_robots({"robot1": SCALE}, "--scenario", str(sure_house),
                             "--detection", "vision")["robot1"]
    # three rounds, standing 0.6 s at each place before and after its word (the bag's window is 0.5 s)
    taught = subprocess.run([sys.executable, str(HERE / "teach.py"), str(config), str(tmp_path / "bags"),
                             json.dumps(WORDS), "3", "0.6"], capture_output=True, text=True,
                            env=ros2.env, timeout=120)
    assert taught.returncode == 0, taught.stderr
    assert json.loads(taught.stdout)["/robot1/detected_objects"] > 0
    own = yaml.safe_load(config.read_text())
    own["pose"] = {"tf": {"map": "map", "base": "base_link", "topic": "tf", "static_topic": "tf_static"}}
    own["places"] = {}  # no place poses of a scenario's: the robot's own knowledge gives them
    (tmp_path / "own.yaml").write_text(yaml.safe_dump(own))
    site = load_scenario(str(sure_house)).site
    rooms = [rect for r in site.zones["1F"].rooms if (rect := site.rooms[r].rect) is not None]
    fleet = make_fleet(tmp_path, "own" + tmp_path.name[-8:].replace("_", ""))
    fleet.env.update({k: v for k, v in ros2.env.items() if k.startswith("ROS_")})
    try:
        fleet.start("robot1", "robot", "serve", "--robot", "robot1", "--fleet-name", fleet.name,
                    "--listen", fleet.endpoint, "--bag", str(tmp_path / "bags" / "mcap"),
                    "--pose-topic", "/robot1/amcl_pose", "--words-topic", "/speech",
                    "--objects-topic", "/robot1/detected_objects", "--window", "0.5", "--backend", "ros2",
                    "--ros-config", str(tmp_path / "own.yaml"),
                    "--map", str(house_map(tmp_path, rooms)))
        asyncio.run(_robots_live(fleet, ("robot1",)))
        status = subprocess.run([sys.executable, "-m", "onsite", "fleet", "status", "--connect",
                                 fleet.endpoint, "--fleet-name", fleet.name, "--json"],
                                capture_output=True, text=True, env=fleet.env, timeout=60)
        assert status.returncode == 0, status.stderr
        places = json.loads(status.stdout)[0]["places"]
        assert sorted(places) == ["galley", "hall", "lounge"], places  # the teacher's words
        out = subprocess.run([sys.executable, "-m", "onsite", "run", "Bring an apple from the galley to "
                              "the hall", "--planner", "grounded", "--fleet", "--connect", fleet.endpoint,
                              "--fleet-name", fleet.name, "--wait-robots", "robot1", "--json"],
                             capture_output=True, text=True, env=fleet.env, timeout=120)
        (tmp_path / "run.json").write_text(out.stdout)
        assert out.returncode == 0, out.stderr + f" (the run: {tmp_path / 'run.json'})"
        result = json.loads(out.stdout)
        assert result["delivered"] == ["apple"], result
        steps = [(s["skill"], s["argument"]) for s in result["robots"]["robot1"]["steps"]]
        assert steps == [("navigation", "galley"), ("object_detection", "apple"), ("pick", "apple"),
                         ("navigation", "hall"), ("place", "hall")], steps
    finally:
        fleet.stop()
