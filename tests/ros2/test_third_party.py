"""A third party's ROS 2 robot, written with rclpy and standard types only, driven with the
config docs/ros.md gives for it; and the start-up checks, each one line (exit code 2 from
``robot serve``)."""

from __future__ import annotations

import re
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest
import yaml
from fleetproc import free_port
from ros2proc import HERE, Ros2Domain, wait_until

pytestmark = pytest.mark.xdist_group("ros2_third_party")  # one worker: the tests share the robot
DOCS = HERE.parents[1] / "docs" / "ros.md"
MARK = "<!-- example: a ROS 2 robot with standard types -->"


def documented_config() -> dict[str, Any]:
    """The config docs/ros.md gives for a robot with standard types (the block after its mark)."""
    text = DOCS.read_text(encoding="utf-8")
    block = re.search(r"```yaml\n(.*?)```", text[text.index(MARK):], re.DOTALL)
    assert block is not None
    data: dict[str, Any] = yaml.safe_load(block.group(1))
    return data


@pytest.fixture(scope="module")
def robot(ros2: Ros2Domain) -> Iterator[Path]:
    """The third party's robot under the documented namespace; the documented config's file."""
    config = documented_config()
    proc = ros2.start("third-party", sys.executable, str(HERE / "third_party_robot.py"), config["namespace"])
    wait_until(lambda: "up" in (ros2.logs / "third-party.log").read_text(), 30)
    assert proc.poll() is None
    path = ros2.logs / "third_party.yaml"
    path.write_text(yaml.safe_dump(config))
    yield path
    proc.kill()  # a third party's driver need not leave on SIGTERM: nothing of it is checked then
    proc.wait(timeout=10)


def changed(path: Path, name: str, edit: dict[str, Any]) -> Path:
    """The config at ``path`` with its top-level entries ``edit`` merged in, as another file."""
    data = yaml.safe_load(path.read_text())
    for key, value in edit.items():
        data[key] = {**data[key], **value} if isinstance(value, dict) and key in data else value
    out = path.with_name(name)
    out.write_text(yaml.safe_dump(data))
    return out


def replaced(path: Path, name: str, entries: dict[str, Any]) -> Path:
    """The config at ``path`` with its top-level ``entries`` replaced whole, as another file."""
    out = path.with_name(name)
    out.write_text(yaml.safe_dump({**yaml.safe_load(path.read_text()), **entries}))
    return out


def nav(place: str) -> dict[str, str]:
    return {"skill": "navigation", "argument": place}


def test_the_documented_config_drives_the_robot_end_to_end(ros2: Ros2Domain, robot: Path) -> None:
    config = changed(robot, "short_release.yaml", {"place": {"service": {
        "name": "release", "type": "std_srvs/srv/Trigger", "request": "", "timeout": 1}},
        "places": {**yaml.safe_load(robot.read_text())["places"], "cellar": {"x": -3.0, "y": 0.0}}})
    done = ros2.drive(config, [
        nav("entrance"), {"skill": "object_detection", "argument": "apple"}, nav("kitchen"),
        {"skill": "object_detection", "argument": "apple"}, {"skill": "pick", "argument": "apple"},
        nav("entrance"), {"skill": "place", "argument": "entrance"}, nav("cellar")])
    reasons = [o["reason"] or "ok" for o in done["outcomes"]]
    assert reasons[:7] == ["ok", "nothing here", "ok", "ok", "ok", "ok",
                           "place: /tb4/release did not answer within 1 s"], done
    assert reasons[7] == "navigation to cellar ABORTED: error_code 9002: goal off the map"
    assert done["pose"] == [1.5, 1.5]  # the robot's own pose topic, after its last drive


def test_its_detector_on_vision_msgs_gives_its_arm_the_apples_pose(ros2: Ros2Domain, robot: Path) -> None:
    """Detection on the robot's own Detection3DArray; its arm's action takes the pose the detector
    saw the apple at (the goal's pose field), and a pick before any detection is refused."""
    config = replaced(robot, "posed_pick.yaml", {
        "detection": {"kind": "topic", "name": "detected_objects", "min_score": 0.5, "timeout": 5,
                      "type": "vision_msgs/msg/Detection3DArray"},
        "pick": {"action": {"name": "grasp_at", "type": "nav2_msgs/action/NavigateToPose",
                            "goal": "behavior_tree", "pose": "pose", "success": "",
                            "message": "error_msg", "timeout": 5}}})
    done = ros2.drive(config, [nav("kitchen"), {"skill": "pick", "argument": "apple"},
                               {"skill": "object_detection", "argument": "apple"},
                               {"skill": "pick", "argument": "apple"}])
    reasons = [o["reason"] or "ok" for o in done["outcomes"]]
    assert reasons[1].startswith("pick apple: no pose of it was detected"), done
    assert reasons[2:] == ["ok", "ok"], done
    wrong = replaced(config, "posed_wrongly.yaml", {"pick": {"action": {
        "name": "grasp_at", "type": "nav2_msgs/action/NavigateToPose", "goal": "behavior_tree",
        "success": "", "message": "error_msg", "pose": "behavior_tree"}}})
    refused = ros2.drive(wrong, [])
    assert "field 'behavior_tree' (pose) is string, not geometry_msgs/PoseStamped" in refused["setup_error"]


def test_a_rejected_goal_fails_saying_so(ros2: Ros2Domain, robot: Path) -> None:
    config = changed(robot, "rejecting.yaml", {"navigation": {"behavior_tree": "reject"}})
    done = ros2.drive(config, [nav("kitchen")])
    assert done["outcomes"][0]["reason"] == "/tb4/navigate_to_pose: goal rejected", done


def test_each_start_up_check_is_one_line(ros2: Ros2Domain, robot: Path) -> None:
    trigger = {"name": "grab", "type": "std_srvs/srv/Trigger", "request": ""}
    cases: dict[str, tuple[dict[str, Any], str]] = {
        "missing_type": ({"detection": {"type": "my_robot_msgs/srv/Detect"}},
                         "ROS 2 type my_robot_msgs/srv/Detect does not import"),
        "no_field": ({"pick": {"service": {**trigger, "request": "object"}}},
                     "ROS config: pick: std_srvs/srv/Trigger has no field 'object' for request "
                     "(its fields: none)"),
        "wrong_type": ({"pick": {"service": {**trigger, "success": "message"}}},
                       "ROS config: pick: std_srvs/srv/Trigger's field 'message' (success) is string, "
                       "not boolean"),
        "no_server": ({"navigation": {"action": "nowhere"}, "connect_timeout": 0.5},
                      "no NavigateToPose action server /tb4/nowhere within 0.5 s"),
    }
    procs = {name: serve(ros2, changed(robot, f"{name}.yaml", edit)) for name, (edit, _) in cases.items()}
    for name, (_, line) in cases.items():
        _, err = procs[name].communicate(timeout=60)
        assert procs[name].returncode == 2, (name, err)
        problem = [x for x in err.splitlines() if x.startswith("error:")]
        assert len(problem) == 1 and line in problem[0], (name, err)


def serve(ros2: Ros2Domain, config: Path) -> subprocess.Popen[str]:
    """``onsite robot serve --backend ros2`` on ``config`` (its own hub on a free port)."""
    knowledge = ros2.logs / "knowledge"
    if not knowledge.exists():
        from onsite.knowledge import save_knowledge
        from onsite.knowledge_sets import paper_tables

        save_knowledge({"robot1": paper_tables()["robot1"]}, knowledge)
    return subprocess.Popen(
        [sys.executable, "-m", "onsite", "robot", "serve", "--robot", "robot1", "--scenario", "paper_house",
         "--knowledge", str(next(knowledge.glob("*.json"))), "--backend", "ros2", "--ros-config", str(config),
         "--listen", f"tcp/127.0.0.1:{free_port()}", "--fleet-name", "thirdparty"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ros2.env)
