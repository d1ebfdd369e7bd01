"""A ROS 2 robot's config: ROS 1 type names read in ROS 2's form, names under the namespace, a
written simulated robot's config loads back the same, what is not read yet is refused."""

from __future__ import annotations

from pathlib import Path

import pytest

from onsite.errors import UsageError
from onsite.ros.config import dump_ros_config
from onsite.ros2.backend import resolve
from onsite.ros2.config import load_ros2_config, ros2_type
from onsite.ros2.sim_config import sim_config
from onsite.scenario import load_scenario


@pytest.mark.parametrize(("given", "kind", "read"), [
    ("onsite_msgs/Skill", "srv", "onsite_msgs/srv/Skill"),
    ("onsite_msgs/SkillAction", "action", "onsite_msgs/action/Skill"),
    ("my_msgs/Grasp", "action", "my_msgs/action/Grasp"),
    ("std_srvs/srv/Trigger", "srv", "std_srvs/srv/Trigger"),
])
def test_ros1_type_names_are_read_in_ros2s_form(given: str, kind: str, read: str) -> None:
    assert ros2_type(given, kind) == read  # type: ignore[arg-type]


def test_relative_names_resolve_under_the_namespace() -> None:
    assert resolve("/tb4", "detect") == "/tb4/detect"
    assert resolve("/tb4/", "/map_server/map") == "/map_server/map"
    assert resolve("", "navigate_to_pose") == "navigate_to_pose"


def test_a_simulated_robots_config_loads_back_the_same(tmp_path: Path) -> None:
    config = sim_config(load_scenario("paper_house"), "robot1", 0.1, "topic", "action")
    dump_ros_config(config, tmp_path / "robot1.yaml")
    assert load_ros2_config(tmp_path / "robot1.yaml") == config
    assert config.namespace == "/robot1" and config.pick.interface.type == "onsite_msgs/action/Skill"


def test_tf_as_the_pose_takes_its_frames_and_topics_and_nothing_else(tmp_path: Path) -> None:
    path = tmp_path / "tf.yaml"
    base = "detection: {name: detect}\npick: {name: pick}\nplace: {name: place}\n"
    path.write_text(base + "pose: {tf: {map: map, base: base_footprint, topic: tf}}\n")
    tf = load_ros2_config(path).pose.tf
    assert tf is not None and (tf.map, tf.base, tf.topic, tf.static_topic) == (
        "map", "base_footprint", "tf", "/tf_static")
    path.write_text(base + "pose: {tf: {map: map, bse: base_link}}\n")
    with pytest.raises(UsageError, match="bse"):
        load_ros2_config(path)


def test_the_own_terms_config_of_the_docs_loads(tmp_path: Path) -> None:
    import re

    text = (Path(__file__).parents[2] / "docs" / "ros.md").read_text(encoding="utf-8")
    mark = text.index("<!-- example: a ROS 2 robot on its own terms -->")
    block = re.search(r"```yaml\n(.*?)```", text[mark:], re.DOTALL)
    assert block is not None
    (tmp_path / "tb4.yaml").write_text(block.group(1))
    config = load_ros2_config(tmp_path / "tb4.yaml")
    assert config.detection.topic_type == "vision_msgs/Detection3DArray" and config.pose.tf is not None
    assert config.pick.interface.pose == "target"
