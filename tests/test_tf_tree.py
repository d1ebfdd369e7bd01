"""tf on ROS 2 without tf2_ros: transforms composed through their common root, and a
publisher's unsound transforms (not finite, a zero rotation, a loop) not taken."""

from __future__ import annotations

import math
from types import SimpleNamespace

import pytest

from onsite.ros2.tf_tree import MAX_FRAMES, TfTree


def stamped(parent: str, child: str, x: float, y: float, yaw: float = 0.0,
            z: float = 0.0, w: float | None = None) -> SimpleNamespace:
    """A ``TransformStamped`` as rclpy gives it (a turn of ``yaw`` about z)."""
    rotation = SimpleNamespace(x=0.0, y=0.0, z=math.sin(yaw / 2), w=math.cos(yaw / 2) if w is None else w)
    return SimpleNamespace(header=SimpleNamespace(frame_id=parent), child_frame_id=child,
                           transform=SimpleNamespace(translation=SimpleNamespace(x=x, y=y, z=z),
                                                     rotation=rotation))


def heard(tree: TfTree, *transforms: SimpleNamespace) -> None:
    tree.on_message(SimpleNamespace(transforms=list(transforms)))


def test_map_odom_base_link_composes_as_tf2_does() -> None:
    tree = TfTree()
    heard(tree, stamped("map", "odom", 1.0, 2.0, math.pi / 2), stamped("odom", "base_link", 0.5, 0.0, 0.3))
    pose = tree.pose("map", "base_link")
    assert pose is not None and pose.frame == "map"
    assert [pose.x, pose.y, pose.yaw] == pytest.approx([1.0, 2.5, math.pi / 2 + 0.3])
    back = tree.pose("base_link", "map")  # the inverse
    assert back is not None and back.yaw == pytest.approx(-(math.pi / 2 + 0.3))


def test_frames_that_share_only_a_root_and_a_newer_transform_replacing_the_old() -> None:
    tree = TfTree()
    heard(tree, stamped("/world", "map", 10.0, 0.0), stamped("world", "odom", 0.0, 5.0),
          stamped("odom", "base_link", 1.0, 0.0))
    pose = tree.pose("map", "/base_link")
    assert pose is not None and [pose.x, pose.y] == pytest.approx([-9.0, 5.0])
    heard(tree, stamped("odom", "base_link", 2.0, 0.0))
    moved = tree.pose("map", "base_link")
    assert moved is not None and moved.x == pytest.approx(-8.0)


def test_frames_not_connected_have_no_pose() -> None:
    tree = TfTree()
    assert tree.pose("map", "base_link") is None
    heard(tree, stamped("odom", "base_link", 1.0, 0.0))
    assert tree.pose("map", "base_link") is None


@pytest.mark.parametrize("bad", [
    stamped("map", "odom", math.nan, 0.0), stamped("map", "odom", math.inf, 0.0),
    stamped("map", "odom", 1e9, 0.0), stamped("map", "odom", 0.0, 0.0, w=0.0),
    stamped("map", "map", 0.0, 0.0), stamped("", "odom", 0.0, 0.0)])
def test_an_unsound_transform_is_not_taken(bad: SimpleNamespace) -> None:
    tree = TfTree()
    heard(tree, bad, stamped("odom", "base_link", 1.0, 0.0))
    assert tree.pose("map", "base_link") is None
    assert tree.pose("odom", "base_link") is not None  # the message's sound ones are


def test_a_transform_that_would_close_a_loop_is_not_taken() -> None:
    tree = TfTree()
    heard(tree, stamped("map", "odom", 1.0, 0.0), stamped("odom", "base_link", 1.0, 0.0),
          stamped("base_link", "map", 0.0, 0.0))
    pose = tree.pose("map", "base_link")
    assert pose is not None and pose.x == pytest.approx(2.0)


def test_a_publisher_cannot_grow_the_tree_without_bound() -> None:
    tree = TfTree()
    heard(tree, *(stamped("map", f"f{i}", 0.0, 0.0) for i in range(MAX_FRAMES + 10)))
    assert tree.pose("map", f"f{MAX_FRAMES - 1}") is not None
    assert tree.pose("map", f"f{MAX_FRAMES + 5}") is None
