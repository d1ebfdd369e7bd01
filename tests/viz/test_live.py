"""The live view: the same channels over Foxglove's WebSocket protocol, on loopback."""

from __future__ import annotations

import json
import struct
import threading

import pytest

from onsite.errors import UsageError
from onsite.viz import Replay
from onsite.viz.channels import run_messages
from onsite.viz.live import LiveServer, stream
from viz.ws_client import advertised, connect


class FakeClock:
    """Time that passes only when the streamer sleeps (a whole run in milliseconds)."""

    def __init__(self, t: float) -> None:
        self.t = t

    def __call__(self) -> float:
        return self.t

    def sleep(self, dt: float) -> None:
        self.t += dt


def test_a_client_gets_every_message_at_its_time(replay: Replay) -> None:
    clock = FakeClock(1_000.0)
    expected = {m.topic for m in run_messages(replay)}
    with LiveServer(port=0) as server:
        counts: dict[str, int] = {}
        player = threading.Thread(target=lambda: counts.update(
            stream(replay, server, client_timeout=30, clock=clock, sleep=clock.sleep)))
        player.start()
        ws = connect(server.port, timeout=10)
        channels = {c: ad["topic"] for c, ad in advertised(ws, len(expected)).items()}
        assert set(channels.values()) == expected  # advertised before anything is logged
        ws.send(json.dumps({"op": "subscribe",
                            "subscriptions": [{"id": c, "channelId": c} for c in channels]}))
        player.join(timeout=60)
        got: dict[str, list[int]] = {}
        while sum(len(v) for v in got.values()) < sum(counts.values()):
            frame = ws.recv()
            if isinstance(frame, bytes) and frame[0] == 1:  # message data
                sub, log_time = struct.unpack_from("<IQ", frame, 1)
                got.setdefault(channels[sub], []).append(log_time)
        ws.close()
    assert {t: len(v) for t, v in got.items()} == counts
    # the run's own messages arrive at the stream's start plus their run time
    logs = sorted(got["/log"])
    ends = sorted(round((1_000.0 + s.end) * 1e9) for t in replay.run.robots.values() for s in t.steps)
    assert set(ends) <= set(logs)
    assert counts["/floor_plan"] > 1  # the scene is repeated for clients that join late
    assert max(max(v) for v in got.values()) == round((1_000.0 + replay.end) * 1e9)


def test_a_taken_port_is_a_usage_error() -> None:
    with LiveServer(port=0) as first, pytest.raises(UsageError, match="give another port"):
        LiveServer(port=first.port).open()
