"""Robots' motion and loads from their traces."""

from __future__ import annotations

import math
from itertools import pairwise

from onsite.core.skills import Skill, Status
from onsite.site import Room
from onsite.viz import Replay
from onsite.viz.motion import position


def _at(replay: Replay, robot: str, t: float) -> str | None:
    """The room a robot is in at time ``t``."""
    x, y = position(replay.tracks[robot], t)
    for rid, room in replay.plan.rooms.items():
        if Room(id=rid, polygon=room.outline).contains(x, y):
            return rid
    return None


def test_a_successful_navigation_ends_in_its_room_and_nothing_else_moves(replay: Replay) -> None:
    for robot, trace in replay.run.robots.items():
        assert _at(replay, robot, 0.0) == replay.plan.robots[robot].start
        for s in trace.steps:
            here = position(replay.tracks[robot], s.start)
            there = position(replay.tracks[robot], s.end)
            if s.skill == Skill.NAVIGATION and s.outcome is Status.SUCCEEDED:
                assert _at(replay, robot, s.end) == replay.plan.resolve(robot, s.argument)
            else:
                assert math.dist(here, there) < 1e-9, (robot, s)


def test_robots_walk_through_doors_not_walls(replay: Replay) -> None:
    """Every leg of a track stays within one room or crosses into the next through a door."""
    doors = {d.at for d in replay.plan.doors}
    for robot, frames in replay.tracks.items():
        assert [f.t for f in frames] == sorted(f.t for f in frames)
        for a, b in pairwise(frames):
            if a.room != b.room:
                assert (a.x - replay.plan.robots[robot].offset[0], a.y) in doors or \
                       (b.x - replay.plan.robots[robot].offset[0], b.y) in doors


def test_loads_follow_picks_and_places(halted_replay: Replay) -> None:
    for robot, trace in halted_replay.run.robots.items():
        changes = halted_replay.carrying[robot]
        picked = [s for s in trace.steps if s.skill == Skill.PICK and s.outcome is Status.SUCCEEDED]
        placed = [s for s in trace.steps if s.skill == Skill.PLACE and s.outcome is Status.SUCCEEDED]
        assert [c.objects for c in changes[1:]].count([]) == len(placed)
        assert [(c.t, c.objects) for c in changes if c.objects] == [(s.end, [s.argument])
                                                                    for s in picked]
    # robot1 halted holding the apple; robot2 delivered the banana
    assert halted_replay.carrying["robot1"][-1].objects == ["apple"]
    assert halted_replay.carrying["robot2"][-1].objects == []


def test_every_track_lasts_the_whole_run(replay: Replay) -> None:
    for frames in replay.tracks.values():
        assert frames[0].t == 0.0 and frames[-1].t == replay.end
