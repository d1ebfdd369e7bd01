"""The live view: the same channels over Foxglove's WebSocket protocol, on loopback."""

from __future__ import annotations

import json
import math
import struct
import threading
from itertools import pairwise

import pytest

from onsite.errors import UsageError
from onsite.execution.trace import StepStart
from onsite.knowledge import KnowledgeSet
from onsite.pipeline import RunResult
from onsite.planning.types import Decomposition
from onsite.scenario import Scenario
from onsite.viz import Replay, build_replay
from onsite.viz.channels import run_messages
from onsite.viz.follow import LiveRun
from onsite.viz.live import LiveServer, stream, wait_for_client
from onsite.viz.motion import position
from viz.test_follow import ORIGIN, Clock, _first_drive
from viz.ws_client import Received, Subscribed, advertised, connect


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


def test_a_live_client_sees_a_robot_drive_before_its_step_ends(run: RunResult, house: Scenario,
                                                               tables: KnowledgeSet) -> None:
    robot, s = _first_drive(run, house, tables)
    clock = Clock()
    with LiveServer(port=0) as server:
        live = LiveRun(server.channels, house.site, tables, clock=clock)
        ws = connect(server.port, timeout=10)
        client = Subscribed(ws, advertised(ws, 7 + len(house.site.robots)))
        assert wait_for_client(server, 10)
        live.planned(run.instruction, run.planner, Decomposition(subtasks=run.subtasks, status=run.status),
                     run.initial_allocation or run.allocation)
        for earlier in run.robots[robot].steps[: s.step - 1]:
            live(robot, earlier)
        live.step_started(robot, StepStart(step=s.step, skill=s.skill, argument=s.argument,
                                           start=s.start))
        ticks = [s.start + (s.end - s.start) * u for u in (0.3, 0.6, 0.9)]
        for t in ticks:
            clock.t = ORIGIN + t
            live.move()
        got: list[Received] = []
        while len(got) < len(ticks):
            m = client.next()
            if m is not None and m.topic == "/tf" and m.message.child_frame_id == robot \
                    and m.log_time > round((ORIGIN + s.start) * 1e9):
                got.append(m)
        ws.close()
    frames = build_replay(run, house.site, tables).tracks[robot]
    start, end = position(frames, s.start), position(frames, s.end)
    assert [m.log_time for m in got] == [round((ORIGIN + t) * 1e9) for t in ticks]
    gaps = [math.dist((m.message.translation.x, m.message.translation.y), end) for m in got]
    assert math.dist(start, end) > gaps[0] > gaps[1] > gaps[2]  # on its way, before the step ended
    for a, b in pairwise(got):  # facing the way it goes
        yaw = 2 * math.atan2(a.message.rotation.z, a.message.rotation.w)
        way = math.atan2(b.message.translation.y - a.message.translation.y,
                         b.message.translation.x - a.message.translation.x)
        assert math.cos(yaw - way) > 0.5
