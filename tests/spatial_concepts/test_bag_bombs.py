"""A bag whose compressed chunks, messages or files decompress to far more than they should (a
decompression bomb, or a header that lies) is refused in one line, within a bounded memory and
time: ROS 1 bz2 and lz4 chunks, ROS 2 MCAP chunks, sqlite3 messages and files compressed whole."""

from __future__ import annotations

import sqlite3
import struct
from pathlib import Path
from typing import Any

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from rosbags.rosbag1 import Writer as Writer1
from rosbags.rosbag2 import CompressionFormat, CompressionMode, StoragePlugin
from rosbags.rosbag2 import Writer as Writer2
from rosbags.typesys import Stores, get_typestore

from helpers import loads_or_one_line
from onsite.spatial_concepts import bag_messages
from onsite.spatial_concepts.bag_messages import inflate, zstd_module
from onsite.spatial_concepts.bags import read_bag

SECOND = 1_000_000_000
BIG = 20_000_000
"""Bytes of zeros a bomb's message holds (it compresses to a few kilobytes)."""


def _messages(ts: Any, words: str) -> list[tuple[str, str, Any]]:
    t = ts.types
    header = t["std_msgs/msg/Header"]
    stamp = t["builtin_interfaces/msg/Time"](sec=0, nanosec=0)
    head = header(seq=0, stamp=stamp, frame_id="map") if "seq" in header.__dataclass_fields__ else \
        header(stamp=stamp, frame_id="map")
    pose = t["geometry_msgs/msg/Pose"](position=t["geometry_msgs/msg/Point"](x=1.0, y=2.0, z=0.0),
                                       orientation=t["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0,
                                                                                      w=1.0))
    cov = t["geometry_msgs/msg/PoseWithCovariance"](pose=pose, covariance=np.zeros(36))
    return [("/amcl_pose", "geometry_msgs/msg/PoseWithCovarianceStamped",
             t["geometry_msgs/msg/PoseWithCovarianceStamped"](header=head, pose=cov)),
            ("/speech", "std_msgs/msg/String", t["std_msgs/msg/String"](data=words))]


def ros1_bag(path: Path, fmt: str, words: str = "kitchen") -> Path:
    """A ROS 1 bag of one pose and one utterance, its chunks compressed with ``fmt``."""
    ts = get_typestore(Stores.ROS1_NOETIC)
    bag = Writer1(path)
    if fmt != "none":
        bag.set_compression(Writer1.CompressionFormat[fmt.upper()])
    return _filled(bag, ts, words, ts.serialize_ros1, path)


def ros2_bag(path: Path, storage: str, mode: str, words: str = "kitchen") -> Path:
    """A ROS 2 bag folder of one pose and one utterance, compressed (zstd) by ``mode``."""
    ts = get_typestore(Stores.ROS2_HUMBLE)
    plugin = StoragePlugin.MCAP if storage == "mcap" else StoragePlugin.SQLITE3
    bag = Writer2(path, version=9, storage_plugin=plugin)
    bag.set_compression(CompressionMode[mode.upper()], CompressionFormat.ZSTD)
    return _filled(bag, ts, words, ts.serialize_cdr, path)


def _filled(bag: Any, ts: Any, words: str, serialize: Any, path: Path) -> Path:
    """Write the pose and the utterance into the new ``bag``, and close it."""
    bag.open()
    for i, (topic, kind, msg) in enumerate(_messages(ts, words)):
        conn = bag.add_connection(topic, kind, typestore=ts)
        bag.write(conn, (i + 1) * SECOND, serialize(msg, kind))
    bag.close()
    return path


def _refusal(path: Path) -> str:
    """The bag reader's one-line error for ``path`` (it must refuse it)."""
    from onsite.errors import UsageError

    with pytest.raises(UsageError) as caught:
        read_bag(path)
    message = str(caught.value)
    assert len(message.splitlines()) == 1 and str(path) in message
    return message


def _set_ros1_size(path: Path, size: int) -> None:
    """Make the bag's one chunk declare ``size`` bytes decompressed (its header's ``size``)."""
    data = bytearray(path.read_bytes())
    field = struct.pack("<I", 9) + b"size="
    at = data.find(field)
    assert at > 0 and data.find(field, at + 1) == -1
    data[at + len(field):at + len(field) + 4] = struct.pack("<I", size)
    path.write_bytes(bytes(data))


@pytest.mark.parametrize("fmt", ["bz2", "lz4"])
def test_a_ros1_bag_as_written_reads(tmp_path: Path, fmt: str) -> None:
    sessions = read_bag(ros1_bag(tmp_path / "b.bag", fmt))
    assert [(s.x, s.y, s.utterance) for s in sessions] == [(1.0, 2.0, "kitchen")]


@pytest.mark.parametrize("fmt", ["bz2", "lz4"])
def test_a_ros1_chunk_that_decompresses_past_what_it_declares_is_one_line(tmp_path: Path,
                                                                          fmt: str) -> None:
    bomb = ros1_bag(tmp_path / "b.bag", fmt, words="0" * BIG)  # tens of megabytes
    assert bomb.stat().st_size < BIG // 100
    _set_ros1_size(bomb, 1_000)  # a header that lies: 1,000 bytes
    message = _refusal(bomb)
    assert "decompresses to more than the 1,000 bytes it declares" in message


@pytest.mark.parametrize(("size", "said"), [(2**32 - 1, "the limit is 256,000,000"),
                                            (200_000_000, "over 1,000 times its size")])
def test_a_ros1_chunk_that_declares_too_much_is_refused_before_reading(tmp_path: Path, size: int,
                                                                       said: str) -> None:
    bag = ros1_bag(tmp_path / "b.bag", "bz2")
    _set_ros1_size(bag, size)
    assert said in _refusal(bag)


def test_an_uncompressed_chunk_is_read_as_the_file_holds_it(tmp_path: Path) -> None:
    bag = ros1_bag(tmp_path / "b.bag", "none")
    _set_ros1_size(bag, 2**32 - 1)  # what it declares is not needed: it is read as it is
    assert [s.utterance for s in read_bag(bag)] == ["kitchen"]


def test_an_mcap_chunk_that_lies_about_its_size_is_one_line(tmp_path: Path) -> None:
    folder = ros2_bag(tmp_path / "b", "mcap", "storage", words="0" * BIG)
    mcap = next(folder.glob("*.mcap"))
    data = mcap.read_bytes()
    true = struct.pack("<Q", _mcap_uncompressed(folder))
    assert data.count(true) >= 1
    mcap.write_bytes(data.replace(true, struct.pack("<Q", 1_000)))  # the chunk and its index
    assert "more than the 1,000 bytes it declares" in _refusal(folder)


def _mcap_uncompressed(folder: Path) -> int:
    """The uncompressed size of the bag's one chunk, as its index says."""
    from rosbags.rosbag2 import Reader

    with Reader(folder) as reader:
        (chunk,) = reader.storage.storages[0].chunks  # type: ignore[attr-defined]
        return int(chunk.uncompressed_size)


def test_mcap_and_compressed_ros2_bags_as_written_read(tmp_path: Path) -> None:
    for storage, mode in [("mcap", "storage"), ("sqlite3", "message"), ("sqlite3", "file")]:
        sessions = read_bag(ros2_bag(tmp_path / f"{storage}-{mode}", storage, mode))
        assert [s.utterance for s in sessions] == ["kitchen"], (storage, mode)


def test_a_compressed_message_bomb_is_one_line(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(bag_messages, "MAX_CHUNK_BYTES", 1_000_000)  # a smaller bomb will do
    folder = ros2_bag(tmp_path / "b", "sqlite3", "message")
    db = next(folder.glob("*.db3"))
    with sqlite3.connect(db) as sql:
        sql.execute("UPDATE messages SET data = ? WHERE id = 2", (zstd_module().compress(b"\0" * BIG),))
    sql.close()
    assert "more than the 1,000,000 bytes" in _refusal(folder)


def test_a_bag_compressed_whole_into_a_bomb_is_one_line(tmp_path: Path,
                                                        monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr(bag_messages, "INFLATION_FLOOR", 1_000_000)
    folder = ros2_bag(tmp_path / "b", "sqlite3", "file")
    compressed = next(folder.glob("*.zstd"))
    compressed.write_bytes(zstd_module().compress(b"\0" * BIG))
    assert "over 1,000 times its size" in _refusal(folder)
    assert not list(folder.glob("*.db3"))  # nothing was written out


def test_inflate_holds_streams_and_refuses_truncation() -> None:
    import bz2

    two = bz2.compress(b"ab") + bz2.compress(b"cd")  # two streams, as bz2 tools write
    assert inflate("bz2", two, 10) == b"abcd" and inflate("none", b"xyz", 3) == b"xyz"
    for wrong in (bz2.compress(b"abc" * 100)[:-8], b"not bz2"):
        with pytest.raises((ValueError, OSError)):
            inflate("bz2", wrong, 1_000)


@pytest.fixture(scope="module")
def small_bags(tmp_path_factory: pytest.TempPathFactory) -> dict[str, bytes]:
    """A small valid ROS 1 bag of each compression, as bytes."""
    tmp = tmp_path_factory.mktemp("bags")
    return {fmt: ros1_bag(tmp / f"{fmt}.bag", fmt, words="kitchen " * 50).read_bytes()
            for fmt in ("bz2", "lz4")}


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(fmt=st.sampled_from(["bz2", "lz4"]), size=st.integers(0, 2**32 - 1),
       flips=st.lists(st.tuples(st.integers(0, 10**6), st.integers(0, 255)), max_size=3))
def test_any_declared_size_or_damaged_chunk_reads_or_is_one_line(
        small_bags: dict[str, bytes], tmp_path: Path, fmt: str, size: int,
        flips: list[tuple[int, int]]) -> None:
    path = tmp_path / f"fuzz-{fmt}.bag"
    path.write_bytes(small_bags[fmt])
    _set_ros1_size(path, size)
    data = bytearray(path.read_bytes())
    for at, value in flips:
        data[at % len(data)] = value
    path.write_bytes(bytes(data))
    loads_or_one_line(read_bag, path)
