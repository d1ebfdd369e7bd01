"""A session's objects from a bag do not depend on how often the detector published: each label
counts as often as one message shows it at once."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from bag_writer import _Writer
from onsite.spatial_concepts.bags import BagTopics, read_bag, seen_at_once


def test_each_label_counts_as_often_as_one_message_shows_it() -> None:
    frames = [["apple", "cup"], ["apple", "apple"], ["cup"], []]
    assert seen_at_once(frames) == ["apple", "apple", "cup"]
    assert seen_at_once([]) == []


def _bag(path: Path, frames: int) -> Path:
    """A teaching of one word at the kitchen, its detector publishing ``frames`` times around it."""
    writer = _Writer(path, "ros1")
    writer.topic("/amcl_pose", "geometry_msgs/msg/PoseStamped")
    writer.topic("/speech", "std_msgs/msg/String")
    writer.topic("/detections", "std_msgs/msg/String")
    writer.write("/amcl_pose", 10 * 10**9, writer.pose("stamped", 1.0, 2.0))
    for i in range(frames):
        writer.write("/detections", 11 * 10**9 + i * 10**7, writer.string(json.dumps(["cup", "apple"])))
    writer.write("/speech", 11 * 10**9 + 5 * 10**6, writer.string("the kitchen"))
    writer.close()
    return path


@pytest.mark.parametrize("frames", [1, 30])
def test_a_detector_at_any_rate_gives_the_same_session(tmp_path: Path, frames: int) -> None:
    topics = BagTopics(objects="/detections")
    (session,) = read_bag(_bag(tmp_path / f"rate{frames}.bag", frames), topics)
    assert sorted(session.objects) == ["apple", "cup"]
