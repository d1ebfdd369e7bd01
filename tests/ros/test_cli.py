"""The ROS commands' misuse: one line, exit 2, saying what to do (no roscore needed)."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

from helpers import cli_one_line_error
from onsite.fleet.robot.robot_backends import robot_backend_names
from onsite.knowledge import save_knowledge
from onsite.knowledge_sets import paper_tables
from onsite.ros.config import load_ros_config
from onsite.ros.sim_config import sim_config
from onsite.scenario import load_scenario


def test_without_ros_the_command_says_how_to_install_it() -> None:
    env = {**os.environ, "ONSITE_ROS_PYTHONPATH": "/nowhere"}
    out = subprocess.run([sys.executable, "-m", "onsite", "ros", "sim-robot", "--robot", "robot1"],
                         capture_output=True, text=True, env=env, timeout=120)
    assert out.returncode == 2
    assert out.stderr.strip().splitlines() == [
        "error: cannot import rospy (No module named 'rospy'): install ROS 1 (Debian/Ubuntu: "
        "apt-get install ros-core python3-rospy python3-actionlib python3-move-base-msgs), or set "
        "ONSITE_ROS_PYTHONPATH to the folder that holds rospy"]


@pytest.mark.parametrize(("args", "message"), [
    (["robot", "serve", "--robot", "robot1", "--backend", "ros1", "--knowledge", "{knowledge}"],
     "--ros-config: robot backend 'ros1' needs its ROS config file"),
    (["robot", "serve", "--robot", "robot1", "--ros-config", "{config}"],
     "--ros-config: a ROS config file is for a ROS robot backend (ros1 or ros2)"),
    (["robot", "serve", "--robot", "robot1", "--backend", "ros1", "--ros-config", "{bad}",
      "--knowledge", "{knowledge}"], "--ros-config: ROS config {bad}: pick: Field required"),
    (["ros", "sim-robot", "--robot", "robot9"], "--robot: unknown robot 'robot9'"),
    (["ros", "sim-robot", "--robot", "robot1", "--detection", "radar"],
     "--detection: use service, topic or vision"),
    (["ros", "sim-robot", "--robot", "robot1", "--skills", "radar"], "--skills: use service or action"),
])
def test_misuse_is_one_line(capsys: pytest.CaptureFixture[str], tmp_path: Path, args: list[str],
                            message: str) -> None:
    config, bad = tmp_path / "robot1.yaml", tmp_path / "bad.yaml"
    config.write_text("{}", encoding="utf-8")
    bad.write_text("detection: {name: /detect}\n", encoding="utf-8")
    knowledge = save_knowledge({"robot1": paper_tables()["robot1"]}, tmp_path / "own")[0]
    given = [a.format(config=config, bad=bad, knowledge=knowledge) for a in args]
    assert cli_one_line_error(capsys, *given).startswith(f"error: {message.format(bad=bad)}")


def test_a_dead_master_stops_the_sim_robot_with_one_line(capsys: pytest.CaptureFixture[str],
                                                         monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("ROS_MASTER_URI", "http://127.0.0.1:9")
    from onsite.ros import runtime

    monkeypatch.setattr(runtime, "_node_name", [])
    line = cli_one_line_error(capsys, "ros", "sim-robot", "--robot", "robot1")
    assert line == ("error: no ROS master answers at http://127.0.0.1:9: start roscore (or set "
                    "ROS_MASTER_URI to the robot's master)")


def test_the_written_config_reads_back_with_every_room_of_the_zone(tmp_path: Path) -> None:
    from onsite.ros.config import dump_ros_config

    sc = load_scenario("paper_house")
    config = sim_config(sc, "robot1", 0.5, "topic")
    dump_ros_config(config, tmp_path / "r.yaml")
    again = load_ros_config(tmp_path / "r.yaml")
    assert again == config and again.detection.name == "/robot1/detections"
    assert set(sc.zone_of("robot1").rooms) <= set(again.places)
    assert (again.places["kitchen"].x, again.places["kitchen"].y) == sc.rooms["kitchen"].centre
    assert "ros1" in robot_backend_names()


def test_the_config_written_with_skills_action_loads(capsys: pytest.CaptureFixture[str],
                                                     monkeypatch: pytest.MonkeyPatch,
                                                     tmp_path: Path) -> None:
    monkeypatch.setenv("ROS_MASTER_URI", "http://127.0.0.1:9")  # written first, then no master
    from onsite.ros import runtime

    monkeypatch.setattr(runtime, "_node_name", [])
    path = tmp_path / "robot1.yaml"
    from onsite.cli import run_cli

    assert run_cli(["ros", "sim-robot", "--robot", "robot1", "--skills", "action",
                    "--write-config", str(path)]) == 2
    assert "no ROS master answers" in capsys.readouterr().err
    config = load_ros_config(path)
    assert config.pick.action is not None and config.pick.service is None
    assert (config.pick.action.name, config.pick.action.type) == ("/robot1/pick_action",
                                                                  "onsite_msgs/SkillAction")
    assert config.place.interface.name == "/robot1/place_action"


def test_an_old_flat_service_entry_still_loads_and_both_forms_are_an_error(tmp_path: Path) -> None:
    from onsite.errors import UsageError

    path = tmp_path / "r.yaml"
    path.write_text("detection: {name: /d}\npick: {kind: service, name: /grasp, request: object}\n"
                    "place: {service: {name: /put}}\n", encoding="utf-8")
    config = load_ros_config(path)
    assert config.pick.service is not None and config.pick.service.request == "object"
    assert config.place.interface.name == "/put"
    path.write_text("detection: {name: /d}\npick: {service: {name: /g}, action: {name: /g}}\n"
                    "place: {name: /put}\n", encoding="utf-8")
    with pytest.raises(UsageError, match="pick: Value error, give exactly one of action or service"):
        load_ros_config(path)


def test_ros_tools_read_onsites_types_from_the_package_it_writes(tmp_path: Path) -> None:
    """``onsite ros msgs``: with the folder on ROS_PACKAGE_PATH, rossrv and rosmsg show the
    texts onsite builds its types from."""
    from onsite.ros.skill_action import GOAL, RESULT
    from onsite.ros.skill_srv import REQUEST, RESPONSE

    out = subprocess.run([sys.executable, "-m", "onsite", "ros", "msgs", "--out", str(tmp_path)],
                         capture_output=True, text=True, timeout=60)
    assert out.returncode == 0 and "wrote" in out.stderr, out.stderr
    env = {**os.environ, "ROS_PACKAGE_PATH": str(tmp_path)}

    def show(tool: str, name: str) -> str:
        done = subprocess.run([tool, "show", name], capture_output=True, text=True, env=env,
                              timeout=60)
        assert done.returncode == 0, done.stderr
        return done.stdout.strip()
    assert show("rossrv", "onsite_msgs/Skill") == f"{REQUEST}---\n{RESPONSE}".strip()
    assert show("rosmsg", "onsite_msgs/SkillGoal") == GOAL.strip()
    assert show("rosmsg", "onsite_msgs/SkillResult") == RESULT.strip()
