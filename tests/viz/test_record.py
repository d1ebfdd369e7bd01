"""The MCAP recording, read back: channels, schemas, message counts and timestamps match the run."""

from __future__ import annotations

import json
import math
import time
from itertools import pairwise
from pathlib import Path
from typing import Any

import pytest

from onsite.execution.clock import WallClock
from onsite.knowledge import KnowledgeSet
from onsite.pipeline import RunResult, run_instruction
from onsite.planning.planners.registry import make_planner
from onsite.scenario import Scenario
from onsite.sim.household import SimulatedHousehold
from onsite.viz import Replay, build_replay
from onsite.viz.channels import pose_times
from onsite.viz.motion import position
from onsite.viz.record import recording_origin, write_mcap
from onsite.viz.scene import OUTCOME_COLOURS, heat
from test_pinned_runs import PINS
from viz.conftest import APPLE_AND_BANANA
from viz.mcap_read import Recorded, read_mcap

NS = 1_000_000_000


@pytest.fixture(scope="module")
def recorded(halted_replay: Replay, tmp_path_factory: pytest.TempPathFactory) -> list[Recorded]:
    path = tmp_path_factory.mktemp("mcap") / "run.mcap"
    counts = write_mcap(halted_replay, path)
    messages, summary = read_mcap(path)
    assert summary == counts  # what the writer says it logged is what the file holds
    return messages


def _on(messages: list[Recorded], topic: str) -> list[Recorded]:
    return [m for m in messages if m.topic == topic]


def test_channels_and_their_schemas(recorded: list[Recorded], halted_replay: Replay) -> None:
    schemas = {m.topic: (m.schema, m.encoding) for m in recorded}
    robots = list(halted_replay.plan.robots)
    expected = {"/floor_plan": "foxglove.SceneUpdate", "/robots": "foxglove.SceneUpdate",
                "/tf": "foxglove.FrameTransform", "/log": "foxglove.Log",
                "/carrying": "foxglove.SceneUpdate",
                **{f"/knowledge/{r}": "foxglove.SceneUpdate" for r in robots}}
    assert {t: s for t, (s, _) in schemas.items() if s.startswith("foxglove.")} == expected
    assert {t for t, (_, enc) in schemas.items() if enc == "json"} == {"/run", "/allocation"}
    assert all(enc == "protobuf" for t, (_, enc) in schemas.items() if t in expected)


def test_floor_plan_has_every_room_and_door(recorded: list[Recorded], halted_replay: Replay) -> None:
    (plan,) = _on(recorded, "/floor_plan")
    ids = [e.id for e in plan.message.entities]
    rooms = sorted(i for i in ids if i.startswith("room/"))
    assert rooms == sorted(f"room/{r}" for r in halted_replay.plan.rooms)
    assert len([i for i in ids if i.startswith("door/")]) == len(halted_replay.plan.doors)
    labels = {e.texts[0].text for e in plan.message.entities if e.texts}
    assert "entrance (gather)" in labels and "kitchen" in labels


def test_one_log_per_skill_call_at_its_end(recorded: list[Recorded], halted_replay: Replay) -> None:
    logs = _on(recorded, "/log")
    for robot, trace in halted_replay.run.robots.items():
        mine = [m for m in logs if m.message.name == robot and " step " in m.message.message]
        assert [m.log_time for m in mine] == [round(s.end * NS) for s in trace.steps]
        assert [m.message.timestamp.seconds * NS + m.message.timestamp.nanos for m in mine] == \
               [m.log_time for m in mine]
        failed = [m for m in mine if m.message.level == 3]  # WARNING
        assert len(failed) == sum(s.outcome.value == "failed" for s in trace.steps)
    halts = [m for m in logs if "out of service" in m.message.message]
    assert [m.message.name for m in halts] == halted_replay.run.halted


def test_poses_at_every_step_boundary(recorded: list[Recorded], halted_replay: Replay) -> None:
    tfs = _on(recorded, "/tf")
    assert len(tfs) == sum(len(pose_times(halted_replay, r)) for r in halted_replay.tracks)
    for robot, trace in halted_replay.run.robots.items():
        mine = {m.log_time: m.message for m in tfs if m.message.child_frame_id == robot}
        assert all(m.parent_frame_id == "map" for m in mine.values())
        for s in trace.steps:
            tf = mine[round(s.end * NS)]
            x, y = position(halted_replay.tracks[robot], s.end)
            assert (tf.translation.x, tf.translation.y) == pytest.approx((x, y))


def test_allocation_then_each_reallocation(recorded: list[Recorded], halted_replay: Replay) -> None:
    alloc = _on(recorded, "/allocation")
    run = halted_replay.run
    assert alloc[0].log_time == 0 and alloc[0].message["kind"] == "initial"
    assert {s: a["robot"] for s, a in alloc[0].message["assignments"].items()} == \
           {s: a.robot for s, a in run.initial_allocation.items()}
    moved = alloc[1:]
    assert [(m.log_time, m.message["subtask"], m.message["from"], m.message["to"]) for m in moved] == \
           [(round(r.time * NS), r.subtask, r.from_robot, r.to) for r in run.reallocations]


def test_loads_and_knowledge_layers(recorded: list[Recorded], halted_replay: Replay) -> None:
    loads = _on(recorded, "/carrying")
    expected = [(round(c.t * NS), ", ".join(c.objects) or None)
                for cs in halted_replay.carrying.values() for c in cs[1:]]
    got = [(m.log_time, m.message.entities[0].texts[0].text if m.message.entities else None)
           for m in loads]
    assert sorted(got, key=str) == sorted(expected, key=str)
    # banana: robot2 knows it (one heat cell per place), robot1 has never seen it (a note)
    (r2,) = _on(recorded, "/knowledge/robot2")
    k2 = halted_replay.knowledge["robot2"]
    assert len(r2.message.entities) == len(k2.places)
    best = max(k2.objects["banana"].presence, key=lambda p: k2.objects["banana"].presence[p])
    assert any(e.texts[0].text.startswith(best) for e in r2.message.entities)
    (r1,) = _on(recorded, "/knowledge/robot1")
    assert [e.texts[0].text for e in r1.message.entities] == ["robot1 has not seen banana"]


def test_rewriting_a_recording_replaces_it(halted_replay: Replay, tmp_path: Path) -> None:
    path = tmp_path / "again.mcap"
    first = write_mcap(halted_replay, path)
    assert write_mcap(halted_replay, path) == first
    assert read_mcap(path)[1] == first


def _yaw(q: Any) -> float:
    assert q.x == 0 and q.y == 0 and q.z ** 2 + q.w ** 2 == pytest.approx(1.0)
    return 2 * math.atan2(q.z, q.w)


def _same_angle(a: float, b: float) -> bool:
    return abs(math.remainder(a - b, math.tau)) < 1e-6


def test_robots_face_their_way_and_keep_it_when_still(recorded: list[Recorded],
                                                      halted_replay: Replay) -> None:
    turned = 0
    for robot, frames in halted_replay.tracks.items():
        tfs = [(m.log_time / NS, _yaw(m.message.rotation)) for m in _on(recorded, "/tf")
               if m.message.child_frame_id == robot]
        moves = [(a.t, b.t, math.atan2(b.y - a.y, b.x - a.x)) for a, b in pairwise(frames)
                 if (a.x, a.y) != (b.x, b.y)]
        for t, yaw in tfs:
            during = [d for t0, t1, d in moves if t0 <= t < t1]
            before = [d for t0, t1, d in moves if t1 <= t]
            if during:  # moving (or setting off): along the path
                assert _same_angle(yaw, during[-1]), (robot, t)
            elif before:  # still after a move: the heading it arrived with
                assert _same_angle(yaw, before[-1]), (robot, t)
            else:  # never moved yet: the map's +x
                assert yaw == pytest.approx(0.0)
        turned += len({round(yaw, 3) for _, yaw in tfs})
    assert turned > 2 * len(halted_replay.tracks)  # they do turn


def test_each_robot_body_shows_which_way_it_faces(recorded: list[Recorded]) -> None:
    (bodies,) = _on(recorded, "/robots")
    for e in bodies.message.entities:
        (arrow,) = e.arrows
        assert e.frame_locked and arrow.pose.orientation.w == 1.0 and arrow.shaft_length > 0


def _rgb(c: Any) -> tuple[float, float, float]:
    return (c.r, c.g, c.b)


def test_robot_colours_mean_robots_only(recorded: list[Recorded]) -> None:
    (bodies,) = _on(recorded, "/robots")
    robots = [_rgb(e.cylinders[0].color) for e in bodies.message.entities]
    heat_scale = [heat(i / 20) for i in range(21)]
    for rgb in robots:
        assert min(math.dist(rgb, o) for o in OUTCOME_COLOURS.values()) > 0.35
        assert min(math.dist(rgb, h) for h in heat_scale) > 0.35
        assert min(math.dist(rgb, other) for other in robots if other is not rgb) > 0.35
    (plan,) = _on(recorded, "/floor_plan")
    fills = {_rgb(e.triangles[0].color) for e in plan.message.entities if e.triangles}
    assert min(math.dist(heat(0.0), f) for f in fills) > 0.3  # no heat looks like a zone's fill
    cells = [_rgb(e.triangles[0].color) for m in recorded if m.topic.startswith("/knowledge/")
             for e in m.message.entities if e.triangles]
    assert cells and all(min(math.dist(c, h) for h in heat_scale) < 0.05 for c in cells)


def test_a_simulated_run_is_recorded_from_the_epoch(recorded: list[Recorded],
                                                    halted_replay: Replay) -> None:
    assert halted_replay.run.started_at is None
    assert "started_at" not in halted_replay.run.model_dump(mode="json")
    assert min(m.log_time for m in recorded) == 0


def test_a_wall_clock_run_is_recorded_at_its_real_start(house: Scenario, tables: KnowledgeSet,
                                                        tmp_path: Path) -> None:
    before = time.time()
    run = run_instruction(APPLE_AND_BANANA, house.site, tables, make_planner("grounded"),
                          SimulatedHousehold(house).backends(), clock=WallClock())
    assert run.clock == "wall" and run.started_at is not None
    assert before <= run.started_at <= time.time()
    again = RunResult.model_validate_json(run.model_dump_json())
    assert again.started_at == run.started_at  # kept in the run's JSON
    write_mcap(build_replay(run, house.site, tables), tmp_path / "wall.mcap")
    messages, _ = read_mcap(tmp_path / "wall.mcap")
    assert min(m.log_time for m in messages) == round(run.started_at * NS)
    for robot, trace in run.robots.items():
        logs = [m.log_time for m in _on(messages, "/log")
                if m.message.name == robot and " step " in m.message.message]
        assert logs == [round((run.started_at + s.end) * NS) for s in trace.steps]


def test_a_run_saved_before_starts_were_recorded_still_loads() -> None:
    pins = json.loads((PINS / "runs.json").read_text())
    old = RunResult.model_validate({**pins["demo_grounded"], "llm": {}, "clock": "wall"})
    assert old.started_at is None and recording_origin(old) == 0.0
