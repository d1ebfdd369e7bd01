"""`onsite learn --bag`: real ROS 1 and ROS 2 (sqlite3, MCAP) bags learn what their JSONL logs do."""

from __future__ import annotations

import json
import shlex
import sqlite3
from pathlib import Path
from typing import Any

import pytest

from bag_writer import _Writer, utterance_log, write_bag
from helpers import run_main
from onsite.errors import UsageError
from onsite.scenario import Scenario
from onsite.spatial_concepts import Observation, generate_sessions, synthetic, write_observations
from onsite.spatial_concepts.bags import BagTopics, read_bag

ALL = BagTopics(objects="/detections", features="/features")


_run = run_main


def _learned(monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str], *args: str
             ) -> dict[str, Any]:
    """What `onsite learn ARGS --robot hsr --json` prints, parsed."""
    assert _run(monkeypatch, "learn", *args, "--robot", "hsr", "--json") == 0
    data: dict[str, Any] = json.loads(capsys.readouterr().out)
    return data


def _bag_name(tmp_path: Path, storage: str) -> Path:
    return tmp_path / ("teaching.bag" if storage == "ros1" else "teaching")


@pytest.mark.parametrize(("storage", "pose", "objects"), [
    ("ros1", "amcl", "json"), ("sqlite3", "stamped", "comma"), ("mcap", "odometry", "vision"),
])
def test_a_bag_learns_the_knowledge_of_its_jsonl_log(
    house: Scenario, tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str], storage: str, pose: str, objects: str,
) -> None:
    sessions = generate_sessions(house, "robot1", visits=10)
    write_observations(sessions, tmp_path / "log.jsonl")
    bag = write_bag(_bag_name(tmp_path, storage), sessions, storage=storage, pose=pose,
                    objects=objects)
    rooms = ",".join(house.zone_of("robot1").rooms)
    from_log = _learned(monkeypatch, capsys, "--observations", str(tmp_path / "log.jsonl"),
                        "--place-words", rooms)
    from_bag = _learned(monkeypatch, capsys, "--bag", str(bag), "--objects-topic", "/detections",
                        "--place-words", rooms)
    assert from_bag == from_log
    assert {p["name"] for p in from_bag["hsr"]["places"]} == set(house.zone_of("robot1").rooms)


@pytest.mark.parametrize("storage", ["ros1", "sqlite3", "mcap"])
def test_sentences_and_features_from_a_bag(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str],
    storage: str,
) -> None:
    sessions, _ = synthetic.teaching_home(1, sessions=40, features=4)
    write_observations(sessions, tmp_path / "log.jsonl")
    bag = write_bag(_bag_name(tmp_path, storage), sessions, storage=storage, objects="labels")
    assert read_bag(bag, ALL) == utterance_log(sessions)
    from_log = _learned(monkeypatch, capsys, "--observations", str(tmp_path / "log.jsonl"))
    from_bag = _learned(monkeypatch, capsys, "--bag", str(bag), "--objects-topic", "/detections",
                        "--features-topic", "/features")
    assert from_bag == from_log


@pytest.mark.parametrize("page", ["README.md", "docs/observations.md"])
def test_the_documented_command_runs(house: Scenario, tmp_path: Path,
                                     monkeypatch: pytest.MonkeyPatch,
                                     capsys: pytest.CaptureFixture[str], page: str) -> None:
    text = (Path(__file__).parents[2] / page).read_text()
    line = next(s.strip() for s in text.splitlines() if s.strip().startswith("onsite learn --bag"))
    args = shlex.split(line.split("#")[0])[1:]
    write_bag(tmp_path / "teaching.bag", generate_sessions(house, "robot2", visits=6))
    monkeypatch.chdir(tmp_path)
    assert _run(monkeypatch, *args) == 0
    assert (tmp_path / "knowledge" / "hsr.json").is_file()
    assert "place names" in capsys.readouterr().err


def test_a_pose_file_in_a_ros2_folder_means_the_folder(tmp_path: Path) -> None:
    sessions = generate_sessions_small()
    bag = write_bag(tmp_path / "b", sessions, storage="mcap")
    (mcap,) = bag.glob("*.mcap")
    assert read_bag(mcap, BagTopics(objects="/detections")) == utterance_log(sessions)


def generate_sessions_small() -> list[Observation]:
    return [Observation(x=1.0, y=2.0, words=["kitchen"], objects=["cup", "cup"]),
            Observation(x=5.0, y=-1.5, words=["bath", "room"], objects=[]),
            Observation(x=-3.0, y=0.25, words=[], objects=["towel"])]


def _error(path: Path, topics: BagTopics = ALL) -> UsageError:
    with pytest.raises(UsageError) as caught:
        read_bag(path, topics)
    return caught.value


def test_bad_bags_are_one_line_naming_the_parameter(tmp_path: Path) -> None:
    bag = write_bag(tmp_path / "b.bag", generate_sessions_small())
    missing = _error(tmp_path / "nope.bag")
    assert missing.param == "bag" and "no such file or folder" in str(missing)
    (tmp_path / "junk.bag").write_bytes(b"not a bag at all")
    assert _error(tmp_path / "junk.bag").param == "bag"
    (tmp_path / "folder").mkdir()
    assert _error(tmp_path / "folder").param == "bag"
    no_topic = _error(bag, BagTopics(pose="/odom"))
    assert no_topic.param == "pose_topic"
    assert "/amcl_pose (geometry_msgs/PoseWithCovarianceStamped)" in str(no_topic)
    assert "/speech (std_msgs/String)" in str(no_topic) and "\n" not in str(no_topic)
    wrong_type = _error(bag, BagTopics(pose="/speech"))
    assert wrong_type.param == "pose_topic" and "std_msgs/String" in str(wrong_type)
    assert "nav_msgs/Odometry" in str(wrong_type)
    no_features = _error(bag, BagTopics(features="/detections"))
    assert no_features.param == "features_topic"
    assert _error(bag, BagTopics(window=-1.0)).param == "window"


def test_an_empty_topic_and_an_utterance_without_a_pose(tmp_path: Path) -> None:
    writer = _Writer(tmp_path / "empty.bag", "ros1")
    writer.topic("/amcl_pose", "geometry_msgs/msg/PoseStamped")
    writer.topic("/speech", "std_msgs/msg/String")
    writer.write("/amcl_pose", 20 * 10**9, writer.pose("stamped", 1.0, 2.0))
    writer.close()
    empty = _error(tmp_path / "empty.bag", BagTopics())
    assert empty.param == "words_topic" and "no messages on /speech" in str(empty)

    writer = _Writer(tmp_path / "early.bag", "ros1")
    writer.topic("/amcl_pose", "geometry_msgs/msg/PoseStamped")
    writer.topic("/speech", "std_msgs/msg/String")
    writer.write("/speech", 10 * 10**9, writer.string("this is the kitchen"))
    writer.write("/amcl_pose", 20 * 10**9, writer.pose("stamped", 1.0, 2.0))
    writer.close()
    early = _error(tmp_path / "early.bag", BagTopics())
    assert early.param == "pose_topic" and "utterance at 0.000 s" in str(early)
    assert read_bag(tmp_path / "early.bag", BagTopics(window=10.0)) == [
        Observation(x=1.0, y=2.0, utterance="this is the kitchen")]


def test_bad_detections_name_the_objects_topic(tmp_path: Path) -> None:
    writer = _Writer(tmp_path / "bad.bag", "ros1")
    for topic, kind in (("/amcl_pose", "geometry_msgs/msg/PoseStamped"),
                        ("/speech", "std_msgs/msg/String"), ("/detections", "std_msgs/msg/String")):
        writer.topic(topic, kind)
    writer.write("/amcl_pose", 10**9, writer.pose("stamped", 1.0, 2.0))
    writer.write("/speech", 2 * 10**9, writer.string("kitchen"))
    writer.write("/detections", 2 * 10**9, writer.string('["cup", '))
    writer.close()
    bad = _error(tmp_path / "bad.bag", BagTopics(objects="/detections"))
    assert bad.param == "objects_topic" and "/detections at 1.000 s: not valid JSON" in str(bad)


@pytest.mark.parametrize(("args", "message"), [
    (["--bag", "x.bag"], "--bag needs --robot"),
    (["--bag", "x.bag", "--observations", "x.jsonl", "--robot", "hsr"], "not both"),
    (["--objects-topic", "/detections"], "go with --bag"),
    (["--bag", "nowhere.bag", "--robot", "hsr"], "--bag: nowhere.bag: no such file or folder"),
])
def test_bag_misuse_exits_2(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                            capsys: pytest.CaptureFixture[str], args: list[str], message: str) -> None:
    monkeypatch.chdir(tmp_path)
    assert _run(monkeypatch, "learn", *args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and message in err[0]


def test_robot_serve_learns_from_a_bag(house: Scenario, tmp_path: Path) -> None:
    from onsite.fleet.robot.robot_process import RobotOptions, robot_knowledge
    from onsite.fleet.wire.session import Endpoints
    from onsite.spatial_concepts import learn_robot

    sessions = generate_sessions(house, "robot2", visits=5)
    bag = write_bag(tmp_path / "b", sessions, storage="sqlite3")
    options = RobotOptions(robot="robot2", scenario="paper_house", endpoints=Endpoints(),
                           bag=(bag, BagTopics(objects="/detections")))
    assert robot_knowledge(house, "robot2", options) == learn_robot("robot2", sessions)
    both = RobotOptions(robot="robot2", scenario="paper_house", endpoints=Endpoints(),
                        bag=options.bag, observations=tmp_path / "log.jsonl")
    with pytest.raises(UsageError, match="one of them"):
        robot_knowledge(house, "robot2", both)


def _without_definitions(bag: Path) -> Path:
    """The ROS 2 bag as ROS 2 Humble records it: no message definitions stored."""
    (db,) = bag.glob("*.db3")
    with sqlite3.connect(db) as con:
        con.execute("DELETE FROM message_definitions")
    con.close()
    return bag


def test_a_ros2_bag_without_type_definitions(tmp_path: Path) -> None:
    sessions = generate_sessions_small()
    bag = _without_definitions(write_bag(tmp_path / "b", sessions, storage="sqlite3"))
    assert read_bag(bag, BagTopics(objects="/detections")) == utterance_log(sessions)
    vision = _without_definitions(write_bag(tmp_path / "v", sessions, storage="sqlite3",
                                            objects="vision"))
    undefined = _error(vision, BagTopics(objects="/detections"))
    assert undefined.param == "objects_topic"
    assert "does not define vision_msgs/Detection2DArray" in str(undefined)


def test_vision_msgs_before_version_4_give_the_best_id() -> None:
    from types import SimpleNamespace as Msg

    from onsite.spatial_concepts.bag_messages import OBJECTS

    old = Msg(detections=[Msg(results=[Msg(id=3, score=0.2), Msg(id=7, score=0.9)]),
                          Msg(results=[])])
    assert OBJECTS["vision_msgs/msg/Detection2DArray"](old) == ["7"]
