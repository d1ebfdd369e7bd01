"""Sinks for a run's channel messages: an MCAP file (Foxglove opens it) or a live server."""

from __future__ import annotations

import io
import json
import logging
from collections.abc import Iterable
from pathlib import Path
from typing import Any

from onsite.core.documents import JsonObject
from onsite.pipeline import RunResult
from onsite.viz.channels import ChannelMessage, run_messages, scene_messages
from onsite.viz.files import write_view
from onsite.viz.replay import Replay
from onsite.viz.sdk import channels as fc
from onsite.viz.sdk import foxglove

log = logging.getLogger(__name__)

JSON_SCHEMAS: dict[str, JsonObject] = {
    "/run": {"type": "object", "title": "onsite.Run", "properties": {
        "instruction": {"type": "string"}, "scenario": {"type": "string"},
        "planner": {"type": "string"}, "success": {"type": "boolean"},
        "makespan": {"type": "number"},
        "state": {"type": "string", "enum": ["running", "finished"]}}},
    "/allocation": {"type": "object", "title": "onsite.Allocation", "properties": {
        "kind": {"type": "string", "enum": ["initial", "reallocation"]}, "time": {"type": "number"},
        "assignments": {"type": "object"}}},
}


def to_ns(t: float) -> int:
    """Log time in nanoseconds of ``t`` seconds."""
    return round(t * 1e9)


class Channels:
    """Channels of one Foxglove context, made on first use with the schema of the first message."""

    def __init__(self, context: foxglove.Context):
        self.context = context
        self.made: JsonObject = {}
        self.counts: dict[str, int] = {}

    def _make(self, m: ChannelMessage) -> Any:
        if isinstance(m.message, dict):
            schema = JSON_SCHEMAS.get(m.topic, {"type": "object"})
            return foxglove.Channel(m.topic, schema=schema, context=self.context)
        kind = getattr(fc, f"{type(m.message).__name__}Channel")
        return kind(m.topic, context=self.context)

    def declare(self, m: ChannelMessage) -> Any:
        """The channel of ``m``'s topic, made (and advertised to sinks) if new."""
        channel = self.made.get(m.topic)
        if channel is None:
            channel = self.made[m.topic] = self._make(m)
        return channel

    def log(self, m: ChannelMessage) -> None:
        """Log one message at its time."""
        self.declare(m).log(m.message, log_time=to_ns(m.time))
        self.counts[m.topic] = self.counts.get(m.topic, 0) + 1


def publish(messages: Iterable[ChannelMessage], context: foxglove.Context) -> dict[str, int]:
    """Log every message on its channel of ``context``; returns messages per topic."""
    channels = Channels(context)
    for m in messages:
        channels.log(m)
    return channels.counts


def publish_scene(replay: Replay, channels: Channels, at: float) -> None:
    """Log the whole-run scene again at time ``at`` (for live clients that joined late)."""
    for m in scene_messages(replay, at):
        channels.log(m)


def recording_origin(run: RunResult) -> float:
    """The epoch second a recording's run time 0 is: a wall-clock run's real start; 0 (1970-01-01
    00:00:00 UTC) for simulated time, or a run saved before starts were recorded."""
    return run.started_at if run.clock == "wall" and run.started_at is not None else 0.0


def write_mcap(replay: Replay, path: Path) -> dict[str, int]:
    """Record a replay to an MCAP file (replacing it), timed from ``recording_origin``; returns
    messages per topic."""
    buffer = io.BytesIO()  # bounded: a replay's messages are (see ``onsite.viz.channels``)
    context = foxglove.Context()
    with foxglove.open_mcap(buffer, context=context):
        counts = publish(run_messages(replay, recording_origin(replay.run)), context)
    write_view(path, buffer.getvalue(), "recording", "run.mcap", "record")
    log.info("recorded %s: %s", path, json.dumps(counts))
    return counts
