"""The MCAP recording, read back: channels, schemas, message counts and timestamps match the run."""

from __future__ import annotations

from pathlib import Path

import pytest

from onsite.viz import Replay
from onsite.viz.channels import pose_times
from onsite.viz.motion import position
from onsite.viz.record import write_mcap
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
