"""A run as timestamped channel messages in Foxglove's well-known schemas.

``run_messages`` is the one translation from a replay to channels; the sinks in
``onsite.viz.record`` (an MCAP file, a live server) only log what it returns.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

from onsite.core.documents import JsonObject
from onsite.core.skills import Status
from onsite.viz.heading import heading, yaw_quaternion
from onsite.viz.motion import Keyframe, position
from onsite.viz.replay import Replay
from onsite.viz.scene import (
    MAP_FRAME,
    floor_entities,
    heat_entity,
    load_entity,
    map_grid,
    note_entity,
    robot_entity,
    stamp,
)
from onsite.viz.sdk import messages as fg

POSE_PERIOD = 0.5  # seconds between pose samples (besides every keyframe)
MAX_RUN_SAMPLES = 2_000
"""Most samples of the regular grid over a whole run (a longer run is sampled more sparsely)."""
MAX_STEP_SAMPLES = 100
"""Most samples within one step, however long it takes."""


@dataclass(frozen=True)
class ChannelMessage:
    """One message: its topic, its time (seconds since ``origin``), a Foxglove message or a dict,
    and the robot whose trace it comes from (None for the scene and the allocation)."""

    topic: str
    time: float
    message: Any
    robot: str | None = None


def _grid(start: float, end: float, most: int) -> set[float]:
    """Multiples of a period (``POSE_PERIOD``, or longer so that at most ``most`` fit) in
    [start, end]; with the shortest period, the points of every such grid coincide."""
    period = max(POSE_PERIOD, (end - start) / most)
    first, last = math.ceil(start / period), math.floor(end / period)
    return {round(i * period, 3) for i in range(first, min(last, first + most) + 1)}


def pose_times(replay: Replay, robot: str) -> list[float]:
    """When a robot's pose is published: every keyframe, step start and end, a regular grid over
    the run and a finer one within each step, both capped in samples whatever the durations."""
    times = {round(k.t, 3) for k in replay.tracks[robot]} | _grid(0.0, replay.end, MAX_RUN_SAMPLES)
    for s in replay.run.robots[robot].steps:
        times |= {round(s.start, 3), round(s.end, 3)} | _grid(s.start, s.end, MAX_STEP_SAMPLES)
    return sorted(t for t in times if t <= replay.end)


def pose_message(robot: str, x: float, y: float, at: float, yaw: float = 0.0) -> ChannelMessage:
    """Where a robot is at time ``at`` and which way it faces: the ``map`` to robot transform."""
    tf = fg.FrameTransform(timestamp=stamp(at), parent_frame_id=MAP_FRAME, child_frame_id=robot,
                           translation=fg.Vector3(x=x, y=y, z=0.0), rotation=yaw_quaternion(yaw))
    return ChannelMessage("/tf", at, tf, robot)


def pose_at(robot: str, frames: list[Keyframe], t: float, at: float) -> ChannelMessage:
    """A robot's pose at run time ``t`` along its keyframes, stamped ``at``."""
    return pose_message(robot, *position(frames, t), at, heading(frames, t))


def _poses(replay: Replay, origin: float) -> list[ChannelMessage]:
    return [pose_at(robot, frames, t, origin + t)
            for robot, frames in replay.tracks.items() for t in pose_times(replay, robot)]


def _loads(replay: Replay, origin: float) -> list[ChannelMessage]:
    out = []
    for robot, changes in replay.carrying.items():
        for c in changes[1:]:
            at = origin + c.t
            gone = fg.SceneEntityDeletion(timestamp=stamp(at), id=f"carry/{robot}")
            update = (fg.SceneUpdate(entities=[load_entity(robot, c.objects, at)]) if c.objects else
                      fg.SceneUpdate(deletions=[gone]))
            out.append(ChannelMessage("/carrying", at, update, robot))
    return out


def _log(t: float, name: str, message: str, level: fg.LogLevel | None = None,
         robot: str | None = None) -> ChannelMessage:
    """A log line at ``t`` (at level Info unless told)."""
    level = fg.LogLevel.Info if level is None else level
    return ChannelMessage("/log", t, fg.Log(timestamp=stamp(t), level=level, message=message,
                                            name=name), robot)


def step_logs(replay: Replay, origin: float = 0.0) -> list[ChannelMessage]:
    """One log line per skill call at its end, and one per halted robot."""
    out = []
    for robot, trace in replay.run.robots.items():
        for s in trace.steps:
            ok = s.outcome is Status.SUCCEEDED
            said = s.outcome.value + ("" if ok or not s.reason else f": {s.reason}")
            out.append(_log(origin + s.end, robot, f"{robot} step {s.step}: {s.skill}({s.argument}) {said}",
                            fg.LogLevel.Info if ok else fg.LogLevel.Warning, robot))
        if trace.halted:
            out.append(_log(origin + trace.end, robot, f"{robot} out of service: {trace.halt_reason}",
                            fg.LogLevel.Error, robot))
    return out


def _assignments(replay: Replay, initial: bool) -> dict[str, JsonObject]:
    run = replay.run
    chosen = run.initial_allocation if initial and run.initial_allocation else run.allocation
    objects = {st.id: st.object for st in run.subtasks}
    return {sid: {"object": objects.get(sid, ""), **a.model_dump(mode="json")} for sid, a in chosen.items()}


def allocation_messages(replay: Replay, origin: float = 0.0) -> list[ChannelMessage]:
    """The initial allocation at time 0 and every reallocation when it happened (JSON and log)."""
    first = _assignments(replay, initial=True)
    out = [ChannelMessage("/allocation", origin, {"kind": "initial", "time": 0.0, "assignments": first})]
    out += [_log(origin, "allocation", f"{sid} {a['object']} -> {a['robot']}: {a['reason']}")
            for sid, a in first.items()]
    final = _assignments(replay, initial=False)
    for r in replay.run.reallocations:
        moved = r.model_dump(mode="json", by_alias=True)
        out.append(ChannelMessage("/allocation", origin + r.time, {"kind": "reallocation", **moved,
                                                          "assignments": final}))
        why = f" ({r.reason})" if r.reason else ""
        out.append(_log(origin + r.time, "allocation", f"{r.subtask} {r.object} reallocated: "
                        f"{r.from_robot} -> {r.to}{why}", fg.LogLevel.Warning))
    return out


def knowledge_messages(replay: Replay, origin: float = 0.0) -> list[ChannelMessage]:
    """Per robot, its places over their rooms coloured by P(place | the selected object)."""
    out = []
    obj = replay.object
    for robot, k in replay.knowledge.items():
        rooms = replay.place_rooms[robot]
        entities = []
        if obj is not None and k.knows(obj):
            entities = [heat_entity(robot, place, replay.plan.rooms[room], p, origin)
                        for place, p in k.ranked_places(obj) if (room := rooms.get(place))]
        else:
            start = replay.plan.rooms[replay.plan.robots[robot].start].centre
            entities = [note_entity(robot, f"{robot} has not seen {obj}", start, origin)]
        out.append(ChannelMessage(f"/knowledge/{robot}", origin, fg.SceneUpdate(entities=entities)))
    return out


def summary(replay: Replay) -> JsonObject:
    """What the run was, in one JSON message."""
    run = replay.run
    return {"instruction": run.instruction, "scenario": run.scenario, "planner": run.planner,
            "knowledge": run.knowledge, "seed": run.seed, "success": run.success,
            "makespan": run.makespan, "delivered": run.delivered, "undelivered": run.undelivered,
            "halted": run.halted, "object": replay.object}


def map_messages(replay: Replay, origin: float = 0.0) -> list[ChannelMessage]:
    """The robots' map on ``/map``, when there is one."""
    grid = replay.occupancy
    return [] if grid is None else [ChannelMessage("/map", origin, map_grid(grid, origin))]


def scene_messages(replay: Replay, origin: float = 0.0) -> list[ChannelMessage]:
    """The messages that hold for the whole run: the map, floor plan, robot bodies, knowledge
    layers."""
    robots = list(replay.plan.robots)
    floor = fg.SceneUpdate(entities=floor_entities(replay.plan, origin))
    return [*map_messages(replay, origin), ChannelMessage("/floor_plan", origin, floor),
            ChannelMessage("/robots", origin, fg.SceneUpdate(
                entities=[robot_entity(r, robots.index(r), origin) for r in replay.tracks])),
            *knowledge_messages(replay, origin)]


def timed_messages(replay: Replay, origin: float = 0.0) -> list[ChannelMessage]:
    """What happens during the run, in time order: poses, loads, step logs, the allocation."""
    timed = (_poses(replay, origin) + _loads(replay, origin) + step_logs(replay, origin)
             + allocation_messages(replay, origin))
    return sorted(timed, key=lambda m: m.time)


def run_messages(replay: Replay, origin: float = 0.0) -> list[ChannelMessage]:
    """Every message of a run, in time order (what holds for the whole run first).

    Times are ``origin`` plus run seconds: 0 for a recording of simulated time, the epoch
    seconds of the start for a live view.
    """
    return [ChannelMessage("/run", origin, summary(replay)), *scene_messages(replay, origin),
            *timed_messages(replay, origin)]
