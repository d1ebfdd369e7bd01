"""Rosbags are read totally: whatever the bytes of a ROS 1 .bag or of a ROS 2 folder's files, a
bag's sessions or one UsageError line, never another exception; message definitions that do not
match their type's name and messages a reader cannot use are refused in one line too."""

from __future__ import annotations

import os
import random
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace as Msg
from typing import Any

import pytest
from rosbags.rosbag1 import Writer as Writer1
from rosbags.rosbag2 import Writer as Writer2
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from bag_writer import _Writer
from helpers import loads_or_one_line
from onsite.errors import UsageError
from onsite.spatial_concepts import Observation
from onsite.spatial_concepts.bag_messages import FEATURES, OBJECTS
from onsite.spatial_concepts.bags import BagTopics, read_bag

SPEECH = BagTopics(pose="/speech")  # a bag of one String topic: parsed in full, then refused
STORAGES = ["ros1", "sqlite3", "mcap"]


def _speech_bag(path: Path, storage: str) -> tuple[Path, Path]:
    """A small bag with one utterance on /speech; the bag and the file holding its messages."""
    writer = _Writer(path, storage)
    writer.topic("/speech", "std_msgs/msg/String")
    writer.write("/speech", 2 * 10**9, writer.string("this is the kitchen"))
    writer.close()
    return path, path if storage == "ros1" else next(p for p in path.iterdir() if p.suffix != ".yaml")


def _bag_name(tmp_path: Path, storage: str) -> Path:
    return tmp_path / ("b.bag" if storage == "ros1" else "b")


def _read(bag: Path, topics: BagTopics = SPEECH) -> object | None:
    return loads_or_one_line(lambda p: read_bag(p, topics), bag)


@pytest.mark.parametrize("storage", STORAGES)
def test_every_truncation_reads_or_is_one_line(tmp_path: Path, storage: str) -> None:
    bag, file = _speech_bag(_bag_name(tmp_path, storage), storage)
    size = file.stat().st_size
    every = 1 if storage == "ros1" else max(1, size // 120)  # ROS 2: metadata.yaml is slow to parse
    for end in range(size - 1, -1, -every):
        if storage != "ros1" or end > 4_000 or end % 40 == 0:  # ROS 1: 4 kB of header padding
            os.truncate(file, end)
            _read(bag)


@pytest.mark.parametrize("storage", STORAGES)
def test_random_and_flipped_bytes_are_one_line(tmp_path: Path, storage: str) -> None:
    bag, file = _speech_bag(_bag_name(tmp_path, storage), storage)
    data = file.read_bytes()
    rng = random.Random(7)
    for _ in range(40):
        file.write_bytes(rng.randbytes(rng.randrange(0, 3_000)))
        _read(bag)
        flipped = bytearray(data)
        for _ in range(rng.randrange(1, 6)):
            flipped[rng.randrange(len(flipped))] = rng.randrange(256)
        file.write_bytes(bytes(flipped))
        _read(bag)


@pytest.mark.parametrize("metadata", [b"\xff\xfe", b"a: [" * 50_000, b"a: " + b"[" * 100 + b"]" * 100,
                                      b"a: &a [1, 1]\n" + b"".join(
                                          b"%c: &%c [*%c, *%c]\n" % (98 + i, 98 + i, 97 + i, 97 + i)
                                          for i in range(20)),
                                      b" " * 2_000_000, b"rosbag2_bagfile_information: 7\n"])
def test_a_bad_metadata_file_is_one_line(tmp_path: Path, metadata: bytes) -> None:
    bag, _ = _speech_bag(tmp_path / "b", "sqlite3")
    (bag / "metadata.yaml").write_bytes(metadata)
    assert _read(bag) is None


def test_the_small_bags_read(tmp_path: Path) -> None:
    for storage in STORAGES:
        (tmp_path / storage).mkdir()
        bag, _ = _speech_bag(_bag_name(tmp_path / storage, storage), storage)
        with pytest.raises(UsageError, match="topic /speech has type std_msgs/String"):
            read_bag(bag, SPEECH)


POSE, STRING = "geometry_msgs/msg/PoseStamped", "std_msgs/msg/String"


def _bag_with(path: Path, ros2: bool, definitions: dict[str, str]) -> Path:
    """A bag of a pose and an utterance, the types named in ``definitions`` defined so."""
    standard = get_typestore(Stores.ROS2_HUMBLE if ros2 else Stores.ROS1_NOETIC)
    own = get_typestore(Stores.EMPTY)
    own.register({**{k: v for k, v in standard.fielddefs.items() if k != STRING},
                  **{k: v for name, text in definitions.items()
                     for k, v in get_types_from_msg(text, name).items()}})
    store = {POSE: own, STRING: own if STRING in definitions else standard}
    bag: Any = Writer2(path, version=9) if ros2 else Writer1(path)
    bag.open()
    xy = ("1", "2") if "geometry_msgs/msg/Point" in definitions else (1.0, 2.0)
    pose = _standard_pose(own, ros2, *xy)
    said = own.types[STRING](data=42) if STRING in definitions else standard.types[STRING](
        data="kitchen")
    for topic, kind, msg, t in (("/amcl_pose", POSE, pose, 1), ("/speech", STRING, said, 2)):
        conn = bag.add_connection(topic, kind, typestore=store[kind])
        serialize = store[kind].serialize_cdr if ros2 else store[kind].serialize_ros1
        bag.write(conn, t * 10**9, serialize(msg, kind))
    bag.close()
    return path


def _standard_pose(store: Any, ros2: bool, x: Any, y: Any) -> Any:
    t = store.types
    stamp = t["builtin_interfaces/msg/Time"](sec=0, nanosec=0)
    header = t["std_msgs/msg/Header"](stamp=stamp, frame_id="map", **({} if ros2 else {"seq": 0}))
    pose = t["geometry_msgs/msg/Pose"](position=t["geometry_msgs/msg/Point"](x=x, y=y, z=0.0),
                                       orientation=t["geometry_msgs/msg/Quaternion"](
                                           x=0.0, y=0.0, z=0.0, w=1.0))
    return t["geometry_msgs/msg/PoseStamped"](header=header, pose=pose)


@pytest.mark.parametrize("ros2", [False, True])
def test_a_definition_that_does_not_match_its_type_is_one_line(tmp_path: Path, ros2: bool) -> None:
    bag = _bag_with(tmp_path / ("s" if ros2 else "s.bag"), ros2, {STRING: "int32 data"})
    with pytest.raises(UsageError) as caught:
        read_bag(bag, BagTopics())
    assert caught.value.param == "words_topic"
    assert "defines std_msgs/String with other fields than ROS does (topic /speech)" in str(caught.value)
    nested = _bag_with(tmp_path / ("p" if ros2 else "p.bag"), ros2,
                       {"geometry_msgs/msg/Point": "string x\nstring y\nfloat64 z"})
    with pytest.raises(UsageError, match="defines geometry_msgs/Point, which geometry_msgs/"
                                         "PoseStamped holds,") as caught:
        read_bag(nested, BagTopics())
    assert caught.value.param == "pose_topic"


def _detections_bag(path: Path, text: str) -> Path:
    writer = _Writer(path, "ros1")
    for topic, kind in (("/amcl_pose", "geometry_msgs/msg/PoseStamped"),
                        ("/speech", "std_msgs/msg/String"), ("/detections", "std_msgs/msg/String")):
        writer.topic(topic, kind)
    writer.write("/amcl_pose", 10**9, writer.pose("stamped", 1.0, 2.0))
    writer.write("/speech", 2 * 10**9, writer.string("kitchen"))
    writer.write("/detections", 2 * 10**9, writer.string(text))
    writer.close()
    return path


@pytest.mark.parametrize(("text", "said"), [
    ("[" * 5 + "]" * 5, "nested deeper than 3 levels"),
    ("[" * 40_000 + "]" * 40_000, "JSON nested too deeply"),
    ('["cup", ' + "1" * 5_000 + "]", "not valid JSON"),
    ('[{"label": 3}]', 'holds labels or {"label": ...} objects'),
    (", ".join(["cup"] * 1_001), "1,001 labels in one message; the limit is 1,000"),
    ("[" + ", ".join(['"cup"'] * 1_001) + "]", "1,001 labels in one message"),
    ("x" * 100_001, "a detection message of 100,001 characters"),
    ("cup, a\x1b[2J", "field 'objects.1': object label 'a\\x1b[2J' has control character U+001B"),
])
def test_bad_detections_are_one_line(tmp_path: Path, text: str, said: str) -> None:
    bag = _detections_bag(tmp_path / "d.bag", text)
    with pytest.raises(UsageError) as caught:
        read_bag(bag, BagTopics(objects="/detections"))
    assert said in str(caught.value) and "\n" not in str(caught.value)


def test_a_bag_of_good_detections_still_reads(tmp_path: Path) -> None:
    bag = _detections_bag(tmp_path / "d.bag", '[{"label": "cup", "score": 0.5}, "plate"]')
    assert read_bag(bag, BagTopics(objects="/detections")) == [
        Observation(x=1.0, y=2.0, utterance="kitchen", objects=["cup", "plate"])]


@pytest.mark.parametrize("msg", [
    Msg(detections=[Msg(results=[Msg(hypothesis=Msg(class_id=7, score=0.5))])]),
    Msg(detections=[Msg(results=[Msg(hypothesis=Msg(class_id="cup", score="high"))])]),
    Msg(detections=[Msg(results=[Msg(id=True, score=0.5)])]),
    Msg(detections=7),
    Msg(detections=[Msg(results=[Msg()] * 1_001)]),
])
def test_vision_messages_a_reader_cannot_use_are_refused(msg: Any) -> None:
    with pytest.raises(ValueError, match=r"not|limit"):
        OBJECTS["vision_msgs/msg/Detection2DArray"](msg)


@pytest.mark.parametrize("data", [[0.5] * 4_097, ["1.0"], [True], 3.0, "abc"])
def test_features_a_reader_cannot_use_are_refused(data: Any) -> None:
    with pytest.raises(ValueError, match=r"not|limit"):
        FEATURES["std_msgs/msg/Float64MultiArray"](Msg(data=data))


def test_the_command_on_random_bytes_exits_2_with_one_line(tmp_path: Path) -> None:
    (tmp_path / "junk.bag").write_bytes(random.Random(3).randbytes(20_000))
    done = subprocess.run([sys.executable, "-m", "onsite", "learn", "--bag", "junk.bag", "--robot",
                           "r"], capture_output=True, text=True, timeout=120, cwd=tmp_path, check=False)
    err = done.stderr.strip().splitlines()
    assert done.returncode == 2 and len(err) == 1 and "Traceback" not in done.stderr
    assert err[0].startswith("error: --bag: junk.bag: not a readable ROS 1 .bag file")
