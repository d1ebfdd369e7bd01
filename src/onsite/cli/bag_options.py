"""The options that name a robot's rosbag and its topics (``learn`` and ``robot serve``)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from onsite.cli.groups import MAX_SECONDS, OptionGroup, number_option
from onsite.errors import UsageError

if TYPE_CHECKING:
    from onsite.spatial_concepts import Observation
    from onsite.spatial_concepts.bags import BagTopics


@dataclass(frozen=True)
class BagLog(OptionGroup):
    """A robot's rosbag to learn from: a session per utterance, at its pose, with its objects."""

    bag: Annotated[Path | None, typer.Option(
        "--bag", metavar="PATH", show_default=False,
        help="A ROS 1 .bag file or ROS 2 bag folder (sqlite3 or MCAP) to learn from.")] = None
    pose_topic: Annotated[str, typer.Option(
        "--pose-topic", metavar="TOPIC",
        help="Poses (PoseWithCovarianceStamped, PoseStamped, Odometry).")] = "/amcl_pose"
    words_topic: Annotated[str, typer.Option(
        "--words-topic", metavar="TOPIC",
        help="Utterances (std_msgs/String), one session each.")] = "/speech"
    objects_topic: Annotated[str | None, typer.Option(
        "--objects-topic", metavar="TOPIC", show_default=False,
        help="Detections (std_msgs/String JSON or comma-separated labels, vision_msgs).")] = None
    features_topic: Annotated[str | None, typer.Option(
        "--features-topic", metavar="TOPIC", show_default=False,
        help="Image features (std_msgs/Float32MultiArray or Float64MultiArray).")] = None
    window: Annotated[float, number_option(
        "--window", low=0, high=MAX_SECONDS, metavar="SECONDS",
        help="Objects and features within this many seconds of an utterance.")] = 2.0

    def topics(self) -> BagTopics:
        """The topics and window, for ``read_bag``."""
        from onsite.spatial_concepts.bags import BagTopics

        return BagTopics(pose=self.pose_topic, words=self.words_topic, objects=self.objects_topic,
                         features=self.features_topic, window=self.window)

    def check_unused(self) -> None:
        """Topic options without ``--bag`` are a mistake, not something to ignore."""
        if self.bag is None and (self.objects_topic or self.features_topic):
            raise UsageError("--objects-topic and --features-topic go with --bag PATH")

    def read(self) -> list[Observation]:
        """The bag's sessions (read and checked in full before learning)."""
        from onsite.spatial_concepts.bags import read_bag

        assert self.bag is not None
        return read_bag(self.bag, self.topics())


NO_BAG = BagLog()
"""A command's default when no bag option is given (the group's fields are its options)."""
