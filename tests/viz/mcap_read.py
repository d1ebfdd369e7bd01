"""Reading an MCAP recording back with the ``mcap`` reader, decoding protobuf by its schema."""

from __future__ import annotations

import json
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from google.protobuf import descriptor_pb2, descriptor_pool, message_factory
from mcap.reader import make_reader
from mcap.records import Schema


@dataclass
class Recorded:
    """One message as read back: topic, schema, log time and the decoded message."""

    topic: str
    schema: str
    encoding: str
    log_time: int
    message: Any


def protobuf_decoder(descriptors: bytes, name: str) -> Callable[[bytes], Any]:
    """Decode messages of type ``name`` from a serialised FileDescriptorSet that defines it."""
    files = descriptor_pb2.FileDescriptorSet.FromString(descriptors)
    pool = descriptor_pool.DescriptorPool()
    for f in files.file:
        pool.Add(f)
    kind = message_factory.GetMessageClass(pool.FindMessageTypeByName(name))
    decode: Callable[[bytes], Any] = kind.FromString
    return decode


def _decoder(schema: Schema) -> Callable[[bytes], Any]:
    if schema.encoding == "jsonschema":
        return lambda data: json.loads(data)
    return protobuf_decoder(schema.data, schema.name)


def read_mcap(path: Path) -> tuple[list[Recorded], dict[str, int]]:
    """Every message in log-time order, and the summary's message count per topic."""
    decoders: dict[int, Callable[[bytes], Any]] = {}
    out = []
    with path.open("rb") as f:
        reader = make_reader(f)
        summary = reader.get_summary()
        assert summary is not None and summary.statistics is not None
        counts = {summary.channels[c].topic: n
                  for c, n in summary.statistics.channel_message_counts.items()}
        for schema, channel, msg in reader.iter_messages(log_time_order=True):
            assert schema is not None
            if schema.id not in decoders:
                decoders[schema.id] = _decoder(schema)
            out.append(Recorded(channel.topic, schema.name, channel.message_encoding, msg.log_time,
                                decoders[schema.id](msg.data)))
    return out, counts
