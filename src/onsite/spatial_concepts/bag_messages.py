"""What onsite takes from a bag's messages: a position, an utterance, object labels, features.

Each topic's message type picks its reader: poses from ``geometry_msgs/PoseWithCovarianceStamped``
(``/amcl_pose``), ``geometry_msgs/PoseStamped`` or ``nav_msgs/Odometry``; words from
``std_msgs/String``; detections from ``std_msgs/String`` holding JSON (a list of labels, or of
``{"label": ...}``) or comma-separated labels, or from ``vision_msgs/Detection2DArray`` and
``Detection3DArray`` (each detection's best hypothesis); features from ``std_msgs/Float32MultiArray``
or ``Float64MultiArray``.

Readers are total: a message they cannot use (a value of the wrong type, too many labels or
values, JSON nested too deeply) raises ValueError saying what is wrong, which the bag reader
turns into one line naming the topic and the time.
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from numbers import Integral, Real
from typing import Any

from onsite.errors import UsageError
from onsite.limits import check_shape, parse_json

Reader = Callable[[Any], Any]
FieldDefs = Mapping[str, Any]  # rosbags' ``Typestore.fielddefs``: type -> (constants, fields)
MAX_LABELS = 1_000  # labels of one detection message (a session holds at most as many objects)
MAX_VALUES = 4_096  # values of one features message (as many as a session's histogram)
MAX_DETECTION_CHARS = 100_000
MAX_LIST_DEPTH = 3  # a JSON detection list: [{"label": "cup", ...}, ...]


def _number(value: Any, what: str) -> float:
    """``value`` as a float: a real number (not a boolean, not text) of the message."""
    if isinstance(value, bool) or not isinstance(value, Real):
        raise ValueError(f"{what} is {_kind(value)}, not a number; the bag's message definition "
                         "does not match its type")
    return float(value)


def _string(value: Any, what: str) -> str:
    """``value`` itself if it is text."""
    if not isinstance(value, str):
        raise ValueError(f"{what} is {_kind(value)}, not text; the bag's message definition does "
                         "not match its type")
    return value


def _kind(value: Any) -> str:
    """What a value is, for an error (its type's name; never the value, which may be huge)."""
    return "an integer" if isinstance(value, Integral) else f"a {type(value).__name__}"


def _pose_of_covariance(msg: Any) -> tuple[float, float]:
    """x, y of a pose with covariance (``PoseWithCovarianceStamped``, ``Odometry``)."""
    return _xy(msg.pose.pose.position)


def _pose_of_stamped(msg: Any) -> tuple[float, float]:
    """x, y of a ``PoseStamped``."""
    return _xy(msg.pose.position)


def _xy(position: Any) -> tuple[float, float]:
    """x, y of a ``geometry_msgs/Point``."""
    return _number(position.x, "the position's x"), _number(position.y, "the position's y")


def _text(msg: Any) -> str:
    """The text of a ``std_msgs/String``."""
    return _string(msg.data, "the message's data")


def _labels_of_text(msg: Any) -> list[str]:
    """Labels a ``std_msgs/String`` holds: a JSON list (of labels or ``{"label": ...}``), or
    comma-separated labels."""
    text = _string(msg.data, "the message's data").strip()
    if len(text) > MAX_DETECTION_CHARS:
        raise ValueError(f"a detection message of {len(text):,} characters; the limit is "
                         f"{MAX_DETECTION_CHARS:,}")
    if not text.startswith("["):
        return _at_most([w.strip() for w in text.split(",") if w.strip()])
    items = _json_list(text)
    labels = [i.get("label") if isinstance(i, dict) else i for i in items]
    strings = [w for w in labels if isinstance(w, str)]
    if len(strings) != len(labels):
        raise ValueError('a JSON detection list holds labels or {"label": ...} objects')
    return _at_most([w for w in strings if w.strip()])


def _json_list(text: str) -> list[Any]:
    """The JSON list ``text`` holds, at most ``MAX_LIST_DEPTH`` deep; else a ValueError."""
    try:
        items = parse_json(text, "JSON", line=True, finite=True)
        check_shape(items, "JSON", max_depth=MAX_LIST_DEPTH)
    except UsageError as err:
        raise ValueError(str(err).removeprefix("JSON: ")) from None
    if not isinstance(items, list):
        raise ValueError('a JSON detection list holds labels or {"label": ...} objects')
    return items


def _at_most(labels: list[str]) -> list[str]:
    """The labels, if there are at most ``MAX_LABELS``."""
    if len(labels) > MAX_LABELS:
        raise ValueError(f"{len(labels):,} labels in one message; the limit is {MAX_LABELS:,}")
    return labels


def _labels_of_detections(msg: Any) -> list[str]:
    """One label per ``vision_msgs`` detection: its best-scoring hypothesis's class."""
    detections = _bounded(msg.detections, MAX_LABELS, "detections")
    labels = []
    for detection in detections:
        results = _bounded(detection.results, MAX_LABELS, "hypotheses of a detection")
        if not results:
            continue
        best = max(results, key=_score)
        hypothesis = getattr(best, "hypothesis", best)
        label = getattr(hypothesis, "class_id", None)
        if label is None:
            label = str(_whole(getattr(hypothesis, "id", "")))
        labels.append(_string(label, "a hypothesis's class_id"))
    return [w for w in labels if w]


def _bounded(items: Any, limit: int, what: str) -> Sequence[Any]:
    """A message's sequence field, if it holds at most ``limit`` items."""
    if not isinstance(items, Sequence) or isinstance(items, str | bytes):
        raise ValueError(f"its {what} are {_kind(items)}, not a list; the bag's message "
                         "definition does not match its type")
    if len(items) > limit:
        raise ValueError(f"{len(items):,} {what} in one message; the limit is {limit:,}")
    return items


def _whole(value: Any) -> int | str:
    """A hypothesis id before vision_msgs 4: an integer or text."""
    if isinstance(value, str):
        return value
    if isinstance(value, Integral) and not isinstance(value, bool):
        return int(value)
    raise ValueError(f"a hypothesis's id is {_kind(value)}, not an integer or text")


def _score(result: Any) -> float:
    """A hypothesis's score (``results[i].hypothesis.score``, or ``.score`` before vision_msgs 4)."""
    return _number(getattr(getattr(result, "hypothesis", result), "score", 0.0), "a score")


def _features(msg: Any) -> list[float]:
    """The values of a ``Float32MultiArray`` or ``Float64MultiArray`` (at most ``MAX_VALUES``)."""
    data = msg.data
    if not hasattr(data, "__len__") or isinstance(data, str | bytes):
        raise ValueError(f"its data is {_kind(data)}, not an array of numbers")
    if len(data) > MAX_VALUES:
        raise ValueError(f"{len(data):,} feature values; the limit is {MAX_VALUES:,}")
    return [_number(v, "a feature value") for v in (data.tolist() if hasattr(data, "tolist")
                                                    else data)]


POSES: dict[str, Reader] = {
    "geometry_msgs/msg/PoseWithCovarianceStamped": _pose_of_covariance,
    "nav_msgs/msg/Odometry": _pose_of_covariance,
    "geometry_msgs/msg/PoseStamped": _pose_of_stamped,
}
WORDS: dict[str, Reader] = {"std_msgs/msg/String": _text}
OBJECTS: dict[str, Reader] = {
    "std_msgs/msg/String": _labels_of_text,
    "vision_msgs/msg/Detection2DArray": _labels_of_detections,
    "vision_msgs/msg/Detection3DArray": _labels_of_detections,
}
FEATURES: dict[str, Reader] = {
    "std_msgs/msg/Float32MultiArray": _features,
    "std_msgs/msg/Float64MultiArray": _features,
}
READERS = {"pose_topic": POSES, "words_topic": WORDS, "objects_topic": OBJECTS,
           "features_topic": FEATURES}


def reader_for(param: str, topic: str, msgtype: str | None) -> Reader:
    """The reader of ``topic``'s messages, or a UsageError naming the types it could have."""
    readers = READERS[param]
    if msgtype in readers:
        return readers[msgtype]
    kinds = ", ".join(t.replace("/msg/", "/") for t in readers)
    raise UsageError(f"topic {topic} has type {short_type(msgtype)}; use one of {kinds}", param=param)


def short_type(msgtype: str | None) -> str:
    """A message type as ROS 1 spells it (``std_msgs/String``), or "mixed types" (a topic
    recorded with several)."""
    return "mixed types" if msgtype is None else msgtype.replace("/msg/", "/")


def differing_definition(bag: FieldDefs, standard: FieldDefs, msgtype: str) -> str | None:
    """The first type, ``msgtype`` or one it holds, whose fields in the bag's definitions differ
    from ROS's (``standard``), or None. A type ROS does not define (``vision_msgs``) is read as
    the bag defines it: its readers check the values they take."""
    todo, seen = [msgtype], set()
    while todo:
        name = todo.pop()
        if name in seen:
            continue
        seen.add(name)
        if name not in bag:
            return name
        fields = bag[name][1]
        if name in standard and fields != standard[name][1]:
            return name
        todo.extend(t for _, desc in fields for t in _nested(desc))
    return None


def _nested(desc: Any) -> list[str]:
    """The message types a field's description names (also as array or sequence items)."""
    from rosbags.interfaces import Nodetype

    node, rest = desc
    if node == Nodetype.NAME:
        return [rest]
    if node in (Nodetype.ARRAY, Nodetype.SEQUENCE):
        return _nested(rest[0])
    return []


MAX_CHUNK_BYTES = 256_000_000
"""A bag's chunk (ROS 1, MCAP) or compressed message (ROS 2 sqlite3) decompressed: at most this."""
MAX_INFLATION = 1_000
"""Decompressed bytes a bag may hold per byte of its files, past the first ``INFLATION_FLOOR``:
a small file that decompresses to gigabytes (a decompression bomb) is refused, not read for long."""
INFLATION_FLOOR = 64_000_000


class Inflation:
    """How many decompressed bytes a bag may still give: ``MAX_INFLATION`` per byte of its
    ``size`` bytes on disk (at least ``INFLATION_FLOOR``); ``take`` refuses what is past it."""

    def __init__(self, size: int) -> None:
        self.left = max(INFLATION_FLOOR, MAX_INFLATION * size)
        self.allowed = self.left

    def take(self, count: int, what: str) -> None:
        """Spend ``count`` bytes on ``what``, or a ValueError saying the bag holds too much."""
        if count > MAX_CHUNK_BYTES:
            raise ValueError(f"{what} decompresses to {count:,} bytes; the limit is "
                             f"{MAX_CHUNK_BYTES:,} (a damaged bag, or a decompression bomb)")
        self.left -= count
        if self.left < 0:
            raise ValueError(f"its chunks decompress to more than {self.allowed:,} bytes, over "
                             f"{MAX_INFLATION:,} times its size (a damaged bag, or a decompression bomb)")


def inflate(kind: str, data: bytes, most: int | None = None) -> bytes:
    """``data`` decompressed (``kind``: ``bz2``, ``lz4``, ``zstd``, or ``none``/"" for data as
    is), never holding more than ``most`` bytes (what it declares) nor ``MAX_CHUNK_BYTES``: more
    is a ValueError (a decompression bomb, or a header that lies), as is a damaged or truncated
    stream."""
    most = MAX_CHUNK_BYTES if most is None else min(most, MAX_CHUNK_BYTES)
    if kind in ("", "none"):
        out = data
    else:
        out = b""
        rest = data
        while rest and len(out) <= most:  # one stream after another, as the one-shot functions do
            unpack = _decompressor(kind)
            out += unpack.decompress(rest, max_length=most + 1 - len(out))
            if not unpack.eof and len(out) <= most:
                raise ValueError(f"a {kind} chunk ends before its end-of-stream marker (truncated)")
            rest = unpack.unused_data
    if len(out) > most:
        raise ValueError(f"a {kind or 'plain'} chunk decompresses to more than the {most:,} bytes "
                         "it declares (a damaged bag, or a decompression bomb)")
    return out


def _decompressor(kind: str) -> Any:
    """A streaming decompressor of ``kind`` (``decompress(data, max_length)``, ``eof``,
    ``unused_data``)."""
    if kind == "bz2":
        import bz2

        return bz2.BZ2Decompressor()
    if kind == "lz4":
        from lz4.frame import LZ4FrameDecompressor

        return LZ4FrameDecompressor()
    if kind == "zstd":
        return zstd_module().ZstdDecompressor()
    raise ValueError(f"compression {kind!r} is not one a bag uses (bz2, lz4, zstd)")


def zstd_module() -> Any:
    """Zstandard, as rosbags reads it: the standard library's (3.14) or its backport."""
    try:
        from compression import zstd
    except ImportError:
        from backports import zstd
    return zstd
