"""Learning sessions from a robot's rosbag: a ROS 1 ``.bag`` or a ROS 2 bag folder (sqlite3 or MCAP).

A session is an utterance (one message on the words topic), at the robot's pose at that time
(the latest pose at or before it; else the first within ``window`` seconds after it), with
the objects detected within ``window`` seconds either side of it (each as often as one message
shows it at once, whatever the detector's rate) and, with a features topic,
the features message nearest to it within the window. Times are the bag's receive times.
Bags are read with ``rosbags`` (imported only here, when a bag is read): no ROS install needed.

Reading is total: a damaged, truncated or foreign file, a ``metadata.yaml`` that is too big or
too deep, a message definition that does not match its type's name (``std_msgs/String``
defined as ``int32 data``) or a message a reader cannot use is one UsageError line. So is a
decompression bomb: every compressed chunk (ROS 1 bz2 and lz4, MCAP lz4 and zstd), message
(ROS 2 sqlite3, zstd) or file (a ROS 2 bag compressed whole) is decompressed within a bound
(``bag_messages.Inflation``): what it declares, ``MAX_CHUNK_BYTES``, and in all at most
``MAX_INFLATION`` times the bag's size.
"""

from __future__ import annotations

import math
from bisect import bisect_left, bisect_right
from collections import Counter
from collections.abc import Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from functools import partial
from pathlib import Path
from typing import TYPE_CHECKING, Any, cast

from pydantic import ValidationError

from onsite.errors import UsageError
from onsite.limits import MAX_DEPTH, check_shape, flow_depth, one_line, read_text_file
from onsite.spatial_concepts.bag_messages import (
    Inflation,
    Reader,
    differing_definition,
    inflate,
    reader_for,
    short_type,
    zstd_module,
)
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
MAX_METADATA_BYTES = 1_000_000  # a ROS 2 bag's metadata.yaml
NOT_A_BAG = "not a readable ROS 1 .bag file or ROS 2 bag folder with metadata.yaml"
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


@dataclass
class _Bag:
    """An open bag: its reader, what its decompressed data may still grow to, and its readers
    whose messages are compressed one by one (decompressed here, within that bound)."""

    reader: AnyReader
    inflation: Inflation
    compressed: frozenset[int]

    def raw(self, conn: Any, data: bytes) -> bytes:
        """A message's bytes as serialised (decompressed when its bag compresses messages)."""
        if id(conn.owner) not in self.compressed:
            return data
        out = inflate("zstd", data)
        self.inflation.take(len(out), "a message")
        return out


@contextmanager
def _opened(path: Path) -> Iterator[_Bag]:
    """The bag open for reading; what rosbags cannot read is a UsageError naming the bag."""
    from rosbags.highlevel import AnyReader
    from rosbags.typesys import Stores, get_typestore

    humble = get_typestore(Stores.ROS2_HUMBLE)  # for ROS 2 bags without type definitions
    bag = _bag_path(path)
    inflation = Inflation(_size_on_disk(bag))
    _check_metadata(bag, inflation, path)
    _bound_mcap_chunks()
    with _unreadable(path):
        reader = AnyReader([bag], default_typestore=humble)
        reader.open()
    try:
        with _unreadable(path):
            opened = _Bag(reader, inflation, _bound_chunks(reader, inflation))
        yield opened
    finally:
        with _unreadable(path):
            reader.close()


def _size_on_disk(bag: Path) -> int:
    """The bytes of a ``.bag`` file, or of the files of a ROS 2 bag folder."""
    if bag.is_dir():
        return sum(f.stat().st_size for f in bag.iterdir() if f.is_file())
    return bag.stat().st_size if bag.is_file() else 0


def _bound_chunks(reader: AnyReader, inflation: Inflation) -> frozenset[int]:
    """Bound every chunk's decompression by what it declares, and all of them by ``inflation``
    (checked here, before a message is read); the ids of the ROS 2 readers whose messages are
    compressed one by one, which ``_Bag.raw`` decompresses instead of rosbags."""
    from rosbags.rosbag1 import Reader as Reader1

    compressed = set()
    for one in reader.readers:
        if isinstance(one, Reader1):
            _bound_ros1_chunks(one, inflation)
        elif (owner := _bound_ros2_chunks(one, inflation)) is not None:
            compressed.add(owner)
    return frozenset(compressed)


def _bound_ros2_chunks(one: Any, inflation: Inflation) -> int | None:
    """An MCAP bag's chunks, as its index declares them, within ``inflation``; when the bag
    compresses its messages one by one, the id of their owner (rosbags is told they are not
    compressed: ``_Bag.raw`` decompresses them within the bound)."""
    folder = one.storage  # a bag folder's reader (a lone .mcap or .db3 file's storage itself)
    for storage in getattr(folder, "storages", [folder]):
        for chunk in getattr(storage, "chunks", []):  # MCAP's chunk index
            inflation.take(chunk.uncompressed_size, f"the chunk at byte {chunk.chunk_start_offset:,}")
    if folder.metadata.compression_mode != "message":
        return None
    folder.metadata = folder.metadata._replace(compression_mode=None)
    return id(folder)  # the owner of its connections


def _bound_ros1_chunks(one: Any, inflation: Inflation) -> None:
    """A ROS 1 bag's chunks: each declares its size decompressed (its header's ``size``), which
    ``inflation`` must allow; each is decompressed to at most that."""
    from rosbags.rosbag1.reader import Header, RecordType, decompressors

    kinds = {id(f): k for k, f in decompressors.items()}
    for pos, chunk in list(one.chunks.items()):
        kind = kinds.get(id(chunk.decompressor))
        if kind == "none":
            continue  # read as the file holds it: no larger than the file
        if kind is None:
            raise ValueError(f"the chunk at byte {pos:,} has a compression onsite cannot bound")
        one.bio.seek(pos)
        declared = Header.read(one.bio, RecordType.CHUNK).get_uint32("size")
        inflation.take(declared, f"the chunk at byte {pos:,}")
        one.chunks[pos] = chunk._replace(decompressor=partial(inflate, kind, most=declared))


def _bound_mcap_chunks() -> None:
    """rosbags decompresses an MCAP chunk whole, then compares it with its declared size: here
    it stops past that size (and past ``MAX_CHUNK_BYTES``); a valid chunk reads the same."""
    from rosbags.rosbag2 import storage_mcap

    for kind in ("lz4", "zstd"):
        storage_mcap.DECOMPRESSORS[kind] = partial(_mcap_inflate, kind)


def _mcap_inflate(kind: str, data: bytes, size: int) -> bytes:
    return inflate(kind, data, size)


@contextmanager
def _unreadable(path: Path) -> Iterator[None]:
    """Any error of rosbags' parsers (a damaged or foreign file) as one UsageError line."""
    try:
        yield
    except UsageError:
        raise
    except Exception as err:  # rosbags raises many kinds on bad bytes (decode, struct, index)
        said = one_line(str(err) or type(err).__name__)
        said = said if len(said) <= 200 else said[:197] + "..."
        raise UsageError(f"{path}: {NOT_A_BAG} ({said})", param="bag") from None


def _check_metadata(bag: Path, inflation: Inflation, path: Path) -> None:
    """A ROS 2 folder's ``metadata.yaml``: small, YAML, and not too deep or aliased to read;
    the files of a bag compressed whole decompress within ``inflation``."""
    meta = bag / "metadata.yaml"
    if not bag.is_dir() or not meta.is_file():
        return
    try:
        text = read_text_file(meta, "bag's metadata.yaml", MAX_METADATA_BYTES)
        data = _yaml(text, meta)
        check_shape(data, str(meta))
    except UsageError as err:
        raise UsageError(str(err), param="bag") from None
    info = data.get("rosbag2_bagfile_information") if isinstance(data, dict) else None
    if isinstance(info, dict) and str(info.get("compression_mode", "")).lower() == "file":
        with _unreadable(path):
            for name in info.get("relative_file_paths") or []:
                _check_compressed_file(bag / Path(str(name)).name, inflation)


def _check_compressed_file(file: Path, inflation: Inflation) -> None:
    """A file of a bag compressed whole decompresses within ``inflation`` (counted as it is
    streamed, before rosbags writes it out)."""
    if not file.is_file():
        return  # rosbags names the missing file
    with zstd_module().open(file, "rb") as stream:
        while piece := stream.read(1 << 20):
            inflation.take(len(piece), f"{file.name}")


def _yaml(text: str, meta: Path) -> Any:
    """The YAML data of ``text``, or a UsageError."""
    import yaml

    fast: type[yaml.SafeLoader] = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
    loader = fast if flow_depth(text) <= MAX_DEPTH else yaml.SafeLoader  # libyaml's C stack
    try:
        return yaml.load(text, Loader=loader)
    except (yaml.YAMLError, RecursionError) as err:
        raise UsageError(one_line(f"{meta}: {NOT_A_BAG} (metadata.yaml is not YAML: {err})")[:300]
                         ) from None


def _read_streams(path: Path, topics: BagTopics) -> tuple[dict[str, Stream], int]:
    """Each wanted topic's values in time order, and the bag's start time (ns)."""
    with _opened(path) as bag:
        reader = bag.reader
        readers: dict[str, list[tuple[str, Reader]]] = {}
        for param, topic in topics.wanted().items():
            readers.setdefault(topic, []).append((param, _topic_reader(reader, param, topic, path)))
        streams: dict[str, Stream] = {p: [] for p in topics.wanted()}
        with _unreadable(path):
            start = reader.start_time
        connections = [c for c in reader.connections if c.topic in readers]
        for conn, t, msg in _messages(bag, connections, path):
            where = f"{path}: {conn.topic} at {(t - start) / 1e9:.3f} s"
            for param, read in readers[conn.topic]:
                streams[param].append((t, _value(read, msg, param, where)))
            if len(streams["words_topic"]) > MAX_SESSIONS:
                raise UsageError(f"{path}: more than {MAX_SESSIONS:,} utterances on "
                                 f"{topics.words}; the limit is {MAX_SESSIONS:,}", param="bag")
        return streams, start


def _messages(bag: _Bag, connections: list[Any], path: Path) -> Iterator[tuple[Any, int, Any]]:
    """The connections' messages in time order, deserialised; a damaged one is a UsageError."""
    with _unreadable(path):
        for conn, t, raw in bag.reader.messages(connections=connections):
            yield conn, t, bag.reader.deserialize(bag.raw(conn, raw), conn.msgtype)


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
    _check_definition(reader, kind, topic, path, param)
    return read


def _check_definition(reader: AnyReader, kind: str, topic: str, path: Path, param: str) -> None:
    """The bag's definition of ``kind`` (and the types it holds) must be ROS's own."""
    from rosbags.typesys import Stores, get_typestore

    standard = get_typestore(Stores.ROS2_HUMBLE if reader.is2 else Stores.ROS1_NOETIC)
    bad = differing_definition(reader.typestore.fielddefs, standard.fielddefs, kind)
    if bad is not None:
        within = "" if bad == kind else f", which {short_type(kind)} holds,"
        raise UsageError(one_line(
            f"{path}: the bag defines {short_type(bad)}{within} with other fields than ROS "
            f"does (topic {topic}); record it with the standard message definitions"),
            param=param)


def _value(read: Reader, msg: Any, param: str, where: str) -> Any:
    """What ``read`` takes from one message; a message it cannot use is a UsageError."""
    try:
        return read(msg)
    except (ValueError, TypeError, AttributeError) as err:  # AttributeError: a missing field
        raise UsageError(one_line(f"{where}: {err}"), param=param) from None


def seen_at_once(messages: Sequence[Sequence[str]]) -> list[str]:
    """The objects of a session from the detections messages around its utterance: each label
    as many times as the one message that shows the most of it (two apples seen together are
    two), in the order first seen. A detector's rate does not count: one publishing every frame
    gives what one publishing once does."""
    most: Counter[str] = Counter()
    for labels in messages:
        for label, count in Counter(labels).items():
            most[label] = max(most[label], count)
    return [label for label, count in most.items() for _ in range(count)]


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
        objects = seen_at_once(self._around("objects_topic", t))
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
            return cast(tuple[float, float], poses[i][1])
        if times[0] - t <= self.window:
            return cast(tuple[float, float], poses[0][1])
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
        return cast(list[float], self.streams["features_topic"][best][1])
