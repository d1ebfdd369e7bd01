"""A small Foxglove WebSocket client for the tests: connect, subscribe to all, decode messages."""

from __future__ import annotations

import base64
import json
import socket
import struct
import time
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from viz.mcap_read import protobuf_decoder

SUBPROTOCOL = "foxglove.sdk.v1"
MESSAGE_DATA = 1  # opcode of a binary message-data frame


@dataclass
class Received:
    """One message as a client got it: topic, log time (ns) and the decoded message."""

    topic: str
    log_time: int
    message: Any


def free_port() -> int:
    """A TCP port on 127.0.0.1 that nothing listens on (asked of the OS)."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def connect(port: int, timeout: float = 60.0) -> Any:
    """A client connection to 127.0.0.1:``port``, retried until the server listens."""
    import websocket

    end = time.monotonic() + timeout
    while True:
        try:
            return websocket.create_connection(f"ws://127.0.0.1:{port}", subprotocols=[SUBPROTOCOL],
                                               timeout=timeout)
        except (ConnectionRefusedError, OSError):
            if time.monotonic() > end:
                raise
            time.sleep(0.05)


def decoder(channel: dict[str, Any]) -> Callable[[bytes], Any]:
    """Decode a channel's messages by the schema it advertised (JSON, or protobuf descriptors)."""
    if channel["encoding"] == "json":
        return lambda data: json.loads(data)
    return protobuf_decoder(base64.b64decode(channel["schema"]), channel["schemaName"])


def advertised(ws: Any, topics: int) -> dict[int, dict[str, Any]]:
    """Read frames until ``topics`` channels are advertised; their advertisements by id."""
    channels: dict[int, dict[str, Any]] = {}
    while len(channels) < topics:
        frame = ws.recv()
        if isinstance(frame, str) and json.loads(frame)["op"] == "advertise":
            channels.update({c["id"]: c for c in json.loads(frame)["channels"]})
    return channels


class Subscribed:
    """A connection subscribed to every advertised channel (subscription id = channel id)."""

    def __init__(self, ws: Any, channels: dict[int, dict[str, Any]]):
        self.ws, self.channels = ws, channels
        self.decoders = {c: decoder(ad) for c, ad in channels.items()}
        ws.send(json.dumps({"op": "subscribe",
                            "subscriptions": [{"id": c, "channelId": c} for c in channels]}))

    def next(self) -> Received | None:
        """The next message-data frame, decoded (None for any other frame)."""
        frame = self.ws.recv()
        if not isinstance(frame, bytes) or frame[0] != MESSAGE_DATA:
            return None
        sub, log_time = struct.unpack_from("<IQ", frame, 1)
        return Received(self.channels[sub]["topic"], log_time, self.decoders[sub](frame[13:]))
