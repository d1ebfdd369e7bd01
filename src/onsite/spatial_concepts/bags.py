"""Learning sessions from a robot's rosbag: a ROS 1 ``.bag`` or a ROS 2 bag folder (sqlite3 or MCAP).

A session is an utterance (one message on the words topic), at the robot's pose at that time
(the latest pose at or before it; else the first within ``window`` seconds after it), with
the objects detected within ``window`` seconds either side of it and, with a features topic,
the features message nearest to it within the window. Times are the bag's receive times.
Bags are read with ``rosbags`` (imported only here, when a bag is read): no ROS install needed.
"""

from __future__ import annotations

import math
from bisect import bisect_left, bisect_right
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pydantic import ValidationError

from onsite.errors import UsageError
from onsite.spatial_concepts.bag_messages import Reader, reader_for, short_type
from onsite.spatial_concepts.observations import (
    MAX_SESSIONS,
    Observation,
    check_vocabularies,
    explain_problem,
)

if TYPE_CHECKING:
    from rosbags.highlevel import AnyReader

DEFAULT_WINDOW = 2.0  # seconds either side of an utterance
MAX_WINDOW = 3_600.0
Stream = list[tuple[int, Any]]  # (receive time in ns, value), in time order


@dataclass(frozen=True)
class BagTopics:
    """The topics a bag's sessions come from, and the window (seconds) around an utterance."""

    pose: str = "/amcl_pose"
    words: str = "/speech"
    objects: str | None = None
    features: str | None = None
    window: float = DEFAULT_WINDOW

    def wanted(self) -> dict[str, str]:
        """Parameter name -> topic, for the topics given."""
        named = {"pose_topic": self.pose, "words_topic": self.words,
                 "objects_topic": self.objects, "features_topic": self.features}
        return {p: t for p, t in named.items() if t is not None}


def read_bag(path: Path, topics: BagTopics | None = None) -> list[Observation]:
    """The bag's sessions, in time order; bad input raises a one-line UsageError."""
    topics = topics or BagTopics()
    if not (math.isfinite(topics.window) and 0 <= topics.window <= MAX_WINDOW):
        raise UsageError(f"the window is {topics.window} s; give 0 to {MAX_WINDOW:,.0f} seconds",
                         param="window")
    streams, start = _read_streams(Path(path), topics)
    out = _Sessions(streams, topics, start, Path(path)).all()
    check_vocabularies(out, str(path))
    return out


def _bag_path(path: Path) -> Path:
    """The bag itself: a ``.db3`` or ``.mcap`` file inside a ROS 2 bag folder means the folder."""
    if not path.exists():
        raise UsageError(f"{path}: no such file or folder; give a ROS 1 .bag file or a ROS 2 bag "
                         "folder", param="bag")
    if path.suffix in (".db3", ".mcap") and (path.parent / "metadata.yaml").is_file():
        return path.parent
    return path


@contextmanager
def _opened(path: Path) -> Iterator[AnyReader]:
    """The bag open for reading; what rosbags cannot read is a UsageError naming the bag."""
    from rosbags.highlevel import AnyReader, AnyReaderError
    from rosbags.rosbag1 import ReaderError as Error1
    from rosbags.rosbag2 import ReaderError as Error2
    from rosbags.typesys import Stores, get_typestore

    humble = get_typestore(Stores.ROS2_HUMBLE)  # for ROS 2 bags without type definitions
    try:
        with AnyReader([_bag_path(path)], default_typestore=humble) as reader:
            yield reader
    except (AnyReaderError, Error1, Error2, OSError) as err:
        raise UsageError(f"{path}: not a readable ROS 1 .bag file or ROS 2 bag folder with "
                         f"metadata.yaml ({err})", param="bag") from None


def _read_streams(path: Path, topics: BagTopics) -> tuple[dict[str, Stream], int]:
    """Each wanted topic's values in time order, and the bag's start time (ns)."""
    with _opened(path) as reader:
        readers: dict[str, list[tuple[str, Reader]]] = {}
        for param, topic in topics.wanted().items():
            readers.setdefault(topic, []).append((param, _topic_reader(reader, param, topic, path)))
        streams: dict[str, Stream] = {p: [] for p in topics.wanted()}
        start = reader.start_time
        connections = [c for c in reader.connections if c.topic in readers]
        for conn, t, raw in reader.messages(connections=connections):
            msg = reader.deserialize(raw, conn.msgtype)
            where = f"{path}: {conn.topic} at {(t - start) / 1e9:.3f} s"
            for param, read in readers[conn.topic]:
                streams[param].append((t, _value(read, msg, param, where)))
            if len(streams["words_topic"]) > MAX_SESSIONS:
                raise UsageError(f"{path}: more than {MAX_SESSIONS:,} utterances on "
                                 f"{topics.words}; the limit is {MAX_SESSIONS:,}", param="bag")
        return streams, start


def _topic_reader(reader: AnyReader, param: str, topic: str, path: Path) -> Reader:
    """The reader of ``topic``'s messages: the bag must have the topic, of a known type."""
    infos = reader.topics
    if topic not in infos:
        listing = ", ".join(f"{n} ({short_type(i.msgtype)})"
                            for n, i in sorted(infos.items())[:30]) or "none"
        raise UsageError(f"{path}: no topic {topic}; the bag's topics: {listing}", param=param)
    kind = infos[topic].msgtype
    read = reader_for(param, topic, kind)
    if kind not in reader.typestore.types:
        raise UsageError(f"{path}: the bag does not define {short_type(kind)} (the type of "
                         f"{topic}); record it with its message definitions", param=param)
    return read


def _value(read: Reader, msg: Any, param: str, where: str) -> Any:
    """What ``read`` takes from one message; a message it cannot use is a UsageError."""
    try:
        return read(msg)
    except ValueError as err:
        raise UsageError(f"{where}: {err}", param=param) from None


class _Sessions:
    """The sessions of a bag's streams: one per utterance."""

    def __init__(self, streams: dict[str, Stream], topics: BagTopics, start: int, path: Path):
        self.streams, self.topics, self.start, self.path = streams, topics, start, path
        self.times = {p: [t for t, _ in s] for p, s in streams.items()}
        self.window = round(topics.window * 1e9)

    def all(self) -> list[Observation]:
        """Every utterance's session, checked like a JSONL log."""
        for param in ("pose_topic", "words_topic"):
            if not self.streams[param]:
                topic = self.topics.wanted()[param]
                raise UsageError(f"{self.path}: no messages on {topic}", param=param)
        out = [self._session(t, text) for t, text in self.streams["words_topic"]]
        lengths = {len(o.features) for o in out if o.features is not None}
        if len(lengths) > 1:
            raise UsageError(f"{self.path}: feature histograms of lengths {sorted(lengths)}; "
                             "give one length", param="features_topic")
        return out

    def _session(self, t: int, text: str) -> Observation:
        """The session of the utterance ``text`` heard at ``t``."""
        where = f"{self.path}: utterance at {(t - self.start) / 1e9:.3f} s"
        x, y = self._pose(t, where)
        objects = [w for labels in self._around("objects_topic", t) for w in labels]
        raw: dict[str, Any] = {"x": x, "y": y, "utterance": text, "objects": objects}
        if self.topics.features is not None:
            raw["features"] = self._nearest_features(t, where)
        try:
            return Observation.model_validate(raw)
        except ValidationError as err:
            raise UsageError(f"{where}: {explain_problem(err)}", param="bag") from err

    def _pose(self, t: int, where: str) -> tuple[float, float]:
        """The latest pose at or before ``t``, else the first within the window after it."""
        times, poses = self.times["pose_topic"], self.streams["pose_topic"]
        i = bisect_right(times, t) - 1
        if i >= 0:
            return poses[i][1]  # type: ignore[no-any-return]
        if times[0] - t <= self.window:
            return poses[0][1]  # type: ignore[no-any-return]
        raise UsageError(f"{where}: no pose on {self.topics.pose} at or before it, nor within "
                         f"{self.topics.window:g} s after", param="pose_topic")

    def _around(self, param: str, t: int) -> Sequence[Any]:
        """The values of ``param``'s topic within the window around ``t``."""
        if param not in self.streams:
            return []
        times = self.times[param]
        lo, hi = bisect_left(times, t - self.window), bisect_right(times, t + self.window)
        return [v for _, v in self.streams[param][lo:hi]]

    def _nearest_features(self, t: int, where: str) -> list[float]:
        """The features message nearest to ``t`` within the window."""
        times = self.times["features_topic"]
        lo, hi = bisect_left(times, t - self.window), bisect_right(times, t + self.window)
        if lo == hi:
            raise UsageError(f"{where}: no features on {self.topics.features} within "
                             f"{self.topics.window:g} s", param="features_topic")
        best = min(range(lo, hi), key=lambda i: abs(times[i] - t))
        return self.streams["features_topic"][best][1]  # type: ignore[no-any-return]
