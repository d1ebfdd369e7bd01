"""Where each robot is and what it carries over a run, from its trace and the floor plan.

A successful navigation step moves the robot from its spot in one room to its spot in the
next (each robot has its own spot in a room, see ``FloorPlan.spot``) through the doors of the
shortest door-graph path, at constant speed over the step's [start, end]; any other step, and a
step that has not ended by the end of the replay, leaves it where it is.
"""

from __future__ import annotations

import math
from contextlib import suppress
from itertools import pairwise

from pydantic import BaseModel

from onsite.core.skills import Skill, Status
from onsite.execution.trace import RobotTrace, Step, loads
from onsite.maps import ZoneMap
from onsite.viz.floorplan import FloorPlan, Point


class Keyframe(BaseModel):
    """A robot's position at a time; positions between keyframes are linear."""

    t: float
    x: float
    y: float
    room: str


class Carry(BaseModel):
    """From time ``t`` on, the robot carries ``objects`` (empty: nothing)."""

    t: float
    objects: list[str]


def zone_map(plan: FloorPlan, zone: str) -> ZoneMap:
    """Door-graph distances of one zone of the plan."""
    centres = {r: plan.rooms[r].centre for r in plan.zones[zone]}
    return ZoneMap(centres, [(d.a, d.b) for d in plan.doors if d.zone == zone])


def room_path(plan: FloorPlan, zone: str, start: str, goal: str, zmap: ZoneMap) -> list[str]:
    """The rooms of a shortest door-graph path from ``start`` to ``goal`` (both included)."""
    path = [start]
    while path[-1] != goal and len(path) <= len(plan.zones[zone]):
        here = path[-1]
        left = zmap.distance(here, goal)
        step = [n for n in plan.neighbours(zone, here)
                if math.isclose(zmap.distance(here, n) + zmap.distance(n, goal), left, abs_tol=1e-6)]
        if not step:
            return [start, goal]
        path.append(step[0])
    return path


def waypoints(plan: FloorPlan, zone: str, rooms: list[str],
              robot: str | None = None) -> list[tuple[Point, str]]:
    """Room centres (``robot``'s spots in them, if given) with the doors between them, each
    with the room it belongs to."""
    def at(room: str) -> Point:
        return plan.spot(robot, room) if robot is not None else plan.rooms[room].centre

    out = [(at(rooms[0]), rooms[0])]
    for a, b in pairwise(rooms):
        with suppress(KeyError):
            out.append((plan.door(zone, a, b), b))
        out.append((at(b), b))
    return out


def _timed(points: list[tuple[Point, str]], start: float, end: float) -> list[Keyframe]:
    """Keyframes along ``points`` at constant speed from ``start`` to ``end``."""
    legs = [math.dist(p, q) for (p, _), (q, _) in pairwise(points)]
    total = sum(legs) or 1.0
    frames, walked = [], 0.0
    for i, ((x, y), room) in enumerate(points):
        walked += legs[i - 1] if i else 0.0
        frames.append(Keyframe(t=start + (end - start) * walked / total, x=x, y=y, room=room))
    return frames


def ended(step: Step, until: float) -> bool:
    """Whether a step has ended by ``until`` (a step still running has no finite end yet)."""
    return math.isfinite(step.end) and step.end <= until + 1e-9


def track(plan: FloorPlan, robot: str, trace: RobotTrace, until: float) -> list[Keyframe]:
    """The robot's keyframes from time 0 to ``until``."""
    spec = plan.robots[robot]
    zmap = zone_map(plan, spec.zone)
    room = spec.start
    x, y = plan.spot(robot, room)
    frames = [Keyframe(t=0.0, x=x, y=y, room=room)]
    for s in trace.steps:
        goal = plan.resolve(robot, s.argument) if s.skill == Skill.NAVIGATION else None
        if s.outcome is not Status.SUCCEEDED or goal is None or goal == room or not zmap.has(goal) \
                or not ended(s, until):
            continue
        rooms = room_path(plan, spec.zone, room, goal, zmap)
        frames += _timed(waypoints(plan, spec.zone, rooms, robot), s.start, s.end)
        room = goal
    last = frames[-1]
    if until > last.t:
        frames.append(last.model_copy(update={"t": until}))
    return frames


def carrying(trace: RobotTrace) -> list[Carry]:
    """When the robot's load changes and what it holds from then on (every object of a load:
    a pick adds one, a place puts down what its step lists)."""
    return [Carry(t=t, objects=held) for t, held in loads(trace)]


def position(frames: list[Keyframe], t: float) -> tuple[float, float]:
    """Interpolated position at time ``t`` (clamped to the first and last keyframe)."""
    if t <= frames[0].t:
        return frames[0].x, frames[0].y
    for a, b in pairwise(frames):
        if a.t <= t <= b.t:
            u = (t - a.t) / (b.t - a.t) if b.t > a.t else 1.0
            return a.x + (b.x - a.x) * u, a.y + (b.y - a.y) * u
    return frames[-1].x, frames[-1].y
