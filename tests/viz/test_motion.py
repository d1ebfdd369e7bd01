"""Robots' motion and loads from their traces."""

from __future__ import annotations

import math
from itertools import combinations, pairwise

import pytest

from onsite.core.skills import Skill, Status
from onsite.site import Room
from onsite.viz import Replay
from onsite.viz.motion import position, track
from viz.shared_home import shared_replay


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


@pytest.mark.parametrize("which", ["two floors", "a shared floor"])
def test_robots_walk_through_doors_not_walls(which: str, replay: Replay) -> None:
    """Every leg of a track stays within one room or crosses into the next through a door."""
    replay = replay if which == "two floors" else shared_replay()
    doors = {d.at for d in replay.plan.doors}
    for frames in replay.tracks.values():
        assert [f.t for f in frames] == sorted(f.t for f in frames)
        for a, b in pairwise(frames):
            if a.room != b.room:
                assert (a.x, a.y) in doors or (b.x, b.y) in doors


def test_robots_sharing_a_room_stand_on_their_own_spots_inside_it() -> None:
    """In the shared run robot1 and the scout start in the entrance, and robot2 joins the scout
    there later: at every keyframe each robot is inside a room (never on a wall or outside) and
    never on the spot of another robot in that room."""
    replay = shared_replay()
    assert _at(replay, "robot1", 0.0) == _at(replay, "scout", 0.0) == "entrance"
    met = 0
    for t in sorted({k.t for frames in replay.tracks.values() for k in frames}):
        where = {r: (_at(replay, r, t), position(frames, t)) for r, frames in replay.tracks.items()}
        for (ra, (room_a, pa)), (rb, (room_b, pb)) in combinations(where.items(), 2):
            if room_a == room_b and room_a is not None:
                met += 1
                assert math.dist(pa, pb) >= 0.6, (t, ra, rb, room_a)
    assert met > 0
    for robot, frames in replay.tracks.items():
        for k in frames:
            assert _at(replay, robot, k.t) is not None, (robot, k)


def test_a_navigation_that_has_not_ended_leaves_the_robot_where_it_was(replay: Replay) -> None:
    """A step still running at the end of the run so far (no end yet, or an end after it)."""
    trace = replay.run.robots["robot1"]
    nav = next(s for s in trace.steps if s.skill == Skill.NAVIGATION and s.outcome is Status.SUCCEEDED)
    before = trace.steps[:trace.steps.index(nav)]
    for end in (nav.start + 50.0, math.inf, math.nan):
        running = trace.model_copy(update={"steps": [*before, nav.model_copy(update={"end": end})]})
        frames = track(replay.plan, "robot1", running, nav.start + 1.0)
        assert position(frames, nav.start + 1.0) == position(frames, nav.start)
        assert frames[-1].t == nav.start + 1.0 and all(math.isfinite(k.t) for k in frames)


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
