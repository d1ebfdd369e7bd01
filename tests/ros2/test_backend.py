"""The ros2 backend over real DDS against simulated ROS 2 robots: Nav2 goals with feedback,
skills as services and actions, cancels and deadlines, a server gone from the graph."""

from __future__ import annotations

import math
import os
import signal
import sys
import time
from pathlib import Path
from typing import Any

import pytest
import yaml
from ros2proc import Ros2Domain, wait_until
from rosproc import wait_for_file

pytestmark = pytest.mark.xdist_group("ros2_backend")  # one worker: the tests share the sim-robots
FAST, SLOW = 0.01, 0.3
"""robot1 drives in tenths of a second; robot2 in seconds (long enough to cancel)."""


@pytest.fixture(scope="module")
def configs(ros2: Ros2Domain, sure_house: Path) -> dict[str, Path]:
    configs: dict[str, Path] = ros2.sim_robots({"robot1": FAST, "robot2": SLOW},
                                               "--scenario", str(sure_house))
    return configs


def calls(*pairs: tuple[str, str]) -> list[dict[str, object]]:
    return [{"skill": s, "argument": a} for s, a in pairs]


def test_navigate_detect_pick_and_place_over_services(ros2: Ros2Domain, configs: dict[str, Path]) -> None:
    done = ros2.drive(configs["robot1"], calls(
        ("navigation", "kitchen"), ("object_detection", "apple"), ("pick", "apple"),
        ("navigation", "entrance"), ("place", "entrance"), ("navigation", "nowhere")))
    reasons = [o["reason"] or "ok" for o in done["outcomes"]]
    assert reasons[:5] == ["ok"] * 5, done
    assert reasons[5].startswith("no pose for place nowhere")
    kitchen = yaml.safe_load(configs["robot1"].read_text())["places"]["entrance"]
    assert done["pose"] == pytest.approx([kitchen["x"], kitchen["y"]], abs=0.01)  # amcl_pose followed


def rewritten(config: Path, out: Path, **changes: object) -> Path:
    """``config`` with its top-level entries ``changes`` replaced, written to ``out``."""
    data = yaml.safe_load(config.read_text())
    data.update(changes)
    out.write_text(yaml.safe_dump(data))
    return out


def test_skills_as_actions_and_detection_on_the_topic(ros2: Ros2Domain, configs: dict[str, Path],
                                                      tmp_path: Path) -> None:
    def action(leaf: str) -> dict[str, object]:
        return {"action": {"name": f"{leaf}_action", "type": "onsite_msgs/action/Skill", "timeout": 5}}
    config = rewritten(configs["robot1"], tmp_path / "actions.yaml", pick=action("pick"),
                       place=action("place"), detection={"kind": "topic", "name": "detections"})
    done = ros2.drive(config, calls(("navigation", "kitchen"), ("object_detection", "orange"),
                                    ("pick", "orange"), ("pick", "banana"), ("object_detection", "banana")))
    reasons = [o["reason"] or "ok" for o in done["outcomes"]]
    assert reasons[:3] == ["ok"] * 3, done
    assert "ABORTED" in reasons[3] and reasons[4] == "object not detected"


def test_detections_as_vision_msgs_with_a_score_threshold_and_class_names(
        ros2: Ros2Domain, configs: dict[str, Path], tmp_path: Path) -> None:
    """The sim-robot's detector publishes Detection3DArray (score 0.9): a label is detected when
    its score reaches min_score, under the name ``classes`` gives its class id."""
    def vision(**more: object) -> dict[str, object]:
        return {"kind": "topic", "name": "detected_objects", "type": "vision_msgs/msg/Detection3DArray",
                "timeout": 5, **more}
    seen = ros2.drive(rewritten(configs["robot1"], tmp_path / "vision.yaml",
                                detection=vision(classes={"towel": "hand_towel"})), calls(
        ("navigation", "office_room"), ("object_detection", "hand_towel"), ("object_detection", "apple"),
        ("object_detection", "towel"), ("object_detection", "coffee")))
    assert [o["reason"] or "ok" for o in seen["outcomes"]] == [
        "ok", "ok", "object not detected", "object not detected", "ok"], seen
    strict = ros2.drive(rewritten(configs["robot1"], tmp_path / "strict.yaml",
                                  detection=vision(min_score=0.95)), calls(
        ("navigation", "office_room"), ("object_detection", "coffee")))
    assert strict["outcomes"][1]["reason"] == "object not detected", strict


def test_a_cancel_and_a_deadline_each_cancel_the_goal_and_the_call_says_so(
        ros2: Ros2Domain, configs: dict[str, Path]) -> None:
    short = rewritten(configs["robot2"], ros2.logs / "short.yaml", navigation={"timeout": 1.0})
    done = ros2.drive(short, [{"skill": "navigation", "argument": "bathroom", "cancel_after": 0.3},
                              {"skill": "navigation", "argument": "child_room"}])
    cancelled, late = done["outcomes"]
    assert cancelled["reason"].startswith("cancelled: navigation to bathroom CANCELED"), done
    assert late["reason"].startswith("cancelled: timed out after 1 s"), done
    assert cancelled["seconds"] < 3 and late["seconds"] < 4
    assert_progress_from_feedback(late)


def assert_progress_from_feedback(outcome: dict[str, Any]) -> None:
    """While the goal ran the backend said Nav2's feedback: a growing fraction done, a
    shrinking distance, seconds left; nothing once the call ended."""
    said = outcome["progress"]
    assert len(said) >= 3, outcome  # several feedbacks over a second of driving
    fractions, left, metres = zip(*said, strict=True)
    assert all(f is not None and 0 <= f <= 1 for f in fractions)
    assert list(fractions) == sorted(fractions) and fractions[-1] > fractions[0]
    assert list(metres) == sorted(metres, reverse=True) and metres[-1] < metres[0]
    assert all(s is not None and s > 0 for s in left)
    assert outcome["progress_after"] == [None, None, None]


def test_a_sim_robot_killed_mid_goal_halts_the_robot_within_its_liveness(
        ros2: Ros2Domain, sure_house: Path, tmp_path: Path) -> None:
    alone = Ros2Domain(tmp_path, ros2.domain + 100)  # its robot2 is the only one
    try:
        config = tmp_path / "slow.yaml"
        sim = alone.sim_robot("robot2", SLOW, config, "--scenario", str(sure_house))
        wait_for_file(config, sim)
        driver = alone.start("driver", sys.executable, str(Path(__file__).parent / "drive.py"),
                             "robot2", str(config), '[{"skill": "navigation", "argument": "child_room"}]')
        log = tmp_path / "driver.log"
        wait_until(lambda: "under way" in log.read_text(), 20)
        os.kill(sim.pid, signal.SIGKILL)
        killed = time.monotonic()
        driver.wait(timeout=20)
        took, out = time.monotonic() - killed, log.read_text()
    finally:
        alone.stop()
    assert "robot halted: the node serving /robot2/navigate_to_pose does not answer" in out, out
    assert took < 5  # the lease (1 s) and a liveness period (0.5 s), with room for a busy machine


def test_the_pose_from_tf_composes_map_to_odom_and_odom_to_base_link(
        ros2: Ros2Domain, configs: dict[str, Path], tmp_path: Path) -> None:
    """A robot whose pose is tf's (a latched map -> odom, odom -> base_link at 20 Hz): the pose
    is map -> base_link, before any goal; a robot with no tf heard has none."""
    tf = ros2.start("tf", sys.executable, str(Path(__file__).parent / "tf_publisher.py"),
                    "1", "2", str(math.pi / 2), "0.5", "0")
    config = rewritten(configs["robot1"], tmp_path / "tf.yaml",
                       pose={"tf": {"map": "map", "base": "base_link"}})
    done = ros2.drive(config, [{"wait_pose": 20}])
    x, y, yaw, frame = done["outcomes"][0]["pose"]
    assert [x, y, yaw] == pytest.approx([1.0, 2.5, math.pi / 2]) and frame == "map"
    tf.kill()
    tf.wait()
    unheard = rewritten(configs["robot1"], tmp_path / "tf_other.yaml",
                        pose={"tf": {"map": "map", "base": "base_link", "topic": "/elsewhere/tf",
                                     "static_topic": "/elsewhere/tf_static"}})
    assert ros2.drive(unheard, [{"wait_pose": 1}])["outcomes"][0]["pose"] is None
