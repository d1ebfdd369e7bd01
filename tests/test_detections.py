"""A detections topic's messages as labels: vision_msgs' detections (Noetic's and ROS 2's shapes)
by score and class names, and the config's topic types checked at load."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import pytest

from onsite.errors import UsageError
from onsite.ros.config import SkillInterface, load_ros_config
from onsite.ros.detections import LatestLabels, SeenPose, labels_of_detections, parser


def ros2_detection(*hypotheses: tuple[str, float]) -> SimpleNamespace:
    return SimpleNamespace(results=[SimpleNamespace(hypothesis=SimpleNamespace(class_id=c, score=s))
                                    for c, s in hypotheses])


def noetic_detection(*hypotheses: tuple[int, float]) -> SimpleNamespace:
    return SimpleNamespace(results=[SimpleNamespace(id=i, score=s) for i, s in hypotheses])


def test_each_detection_gives_its_best_hypothesis_when_it_scores_enough() -> None:
    msg = SimpleNamespace(detections=[ros2_detection(("cup", 0.4), ("apple", 0.8)),
                                      ros2_detection(("banana", 0.3)), ros2_detection()])
    assert labels_of_detections(msg, 0.5) == ["apple"]
    assert labels_of_detections(msg, 0.0) == ["apple", "banana"]
    assert labels_of_detections(msg, 0.5, {"apple": "green_apple"}) == ["green_apple"]
    unsure = SimpleNamespace(detections=[ros2_detection(("apple", float("nan")), ("cup", 0.6))])
    assert labels_of_detections(unsure, 0.5) == ["cup"]  # a score that is no number is not taken


def test_noetics_numeric_class_ids_are_named_by_the_configs_classes() -> None:
    msg = SimpleNamespace(detections=[noetic_detection((47, 0.9)), noetic_detection((3, 0.7))])
    assert labels_of_detections(msg, 0.5, {"47": "cup"}) == ["cup", "3"]


@pytest.mark.parametrize("bad", [
    SimpleNamespace(detections="apple"), SimpleNamespace(detections=[SimpleNamespace(results=7)]),
    SimpleNamespace(detections=[SimpleNamespace(results=[SimpleNamespace(hypothesis=SimpleNamespace(
        class_id=b"\xff", score=0.9))])])])
def test_a_message_not_of_the_type_is_not_taken(bad: SimpleNamespace) -> None:
    latest = LatestLabels("/detected_objects", parser(SkillInterface(
        kind="topic", name="/detected_objects", type="vision_msgs/Detection2DArray")))
    latest.on_message(bad)
    assert latest._latest == (0.0, [])


def config(tmp_path: Path, detection: str) -> Path:
    path = tmp_path / "robot.yaml"
    path.write_text(f"detection: {detection}\npick: {{name: /pick}}\nplace: {{name: /place}}\n")
    return path


def test_a_detections_topic_of_another_type_is_refused_in_one_line(tmp_path: Path) -> None:
    ok = load_ros_config(config(tmp_path, "{kind: topic, name: /d, min_score: 0.25, "
                                          "type: vision_msgs/msg/Detection3DArray, classes: {'47': cup}}")
                         ).detection
    assert (ok.topic_type, ok.min_score, ok.classes) == ("vision_msgs/Detection3DArray", 0.25, {"47": "cup"})
    plain = load_ros_config(config(tmp_path, "{kind: topic, name: /d}")).detection
    assert plain.topic_type == "std_msgs/String"
    with pytest.raises(UsageError, match="a detections topic's type is one of") as err:
        load_ros_config(config(tmp_path, "{kind: topic, name: /d, type: sensor_msgs/Image}"))
    assert "\n" not in str(err.value)
    with pytest.raises(UsageError, match="min_score"):
        load_ros_config(config(tmp_path, "{kind: topic, name: /d, type: vision_msgs/Detection2DArray, "
                                         "min_score: 1.5}"))


def posed(x: float, frame: str = "") -> SimpleNamespace:
    """A Detection3D of an apple (score 0.9) at (x, 2, 0.5), in ``frame`` ('' : the array's)."""
    pose = SimpleNamespace(position=SimpleNamespace(x=x, y=2.0, z=0.5),
                           orientation=SimpleNamespace(x=0.0, y=0.0, z=0.0, w=1.0))
    return SimpleNamespace(header=SimpleNamespace(frame_id=frame), results=[SimpleNamespace(
        hypothesis=SimpleNamespace(class_id="apple", score=0.9), pose=SimpleNamespace(pose=pose))])


def test_a_detection_3d_keeps_where_the_object_was_seen_when_its_pose_is_sound() -> None:
    msg = SimpleNamespace(header=SimpleNamespace(frame_id="map"), detections=[posed(4.0, "camera")])
    latest = LatestLabels("/d", parser(SkillInterface(kind="topic", name="/d",
                                                      type="vision_msgs/msg/Detection3DArray")))
    latest.on_message(msg)
    assert latest.poses["apple"] == SeenPose("camera", (4.0, 2.0, 0.5), (0.0, 0.0, 0.0, 1.0))
    latest.on_message(SimpleNamespace(header=SimpleNamespace(frame_id="map"), detections=[posed(5.0)]))
    assert latest.poses["apple"].frame == "map" and latest.poses["apple"].position[0] == 5.0
    latest.on_message(SimpleNamespace(header=SimpleNamespace(frame_id="map"),
                                      detections=[posed(float("inf"))]))
    assert latest.poses["apple"].position[0] == 5.0  # an unsound pose is not taken
    flat = LatestLabels("/d", parser(SkillInterface(kind="topic", name="/d",
                                                    type="vision_msgs/Detection2DArray")))
    flat.on_message(msg)
    assert flat.poses == {}  # a 2D detection's pose is in the image
