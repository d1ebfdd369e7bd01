"""The closed-loop parallel executor on the simulator."""

from __future__ import annotations

from pathlib import Path

from helpers import tiny_knowledge, tiny_scenario
from onsite.execution.executor import Executor
from onsite.execution.skills import Skill, SkillCall
from onsite.planning.sequence import GroundedSequencer, SubtaskStatus
from onsite.planning.types import Subtask, make_subtasks
from onsite.planning.view import planning_view
from onsite.sim.faults import parse_fault
from onsite.sim.household import SimulatedHousehold


def _setup(tmp_path: Path, faults: list[str] = (), **sim: object):  # type: ignore[no-untyped-def]
    sc = tiny_scenario(tmp_path, **sim)
    ctx = planning_view(sc, tiny_knowledge())
    world = SimulatedHousehold(sc, seed=0, faults=[parse_fault(f, list(sc.robots)) for f in faults])
    seqs = {r: GroundedSequencer(v) for r, v in ctx.robots.items()}
    executor = Executor(world.backends(), {r: v.skills for r, v in ctx.robots.items()})
    return world, seqs, executor


def test_robots_run_in_parallel(tmp_path: Path) -> None:
    world, seqs, ex = _setup(tmp_path)
    apple, sponge = make_subtasks(["apple", "sponge"])
    seqs["r1"].add(apple)
    seqs["r2"].add(sponge)
    trace = ex.run(seqs)
    busy = sum(t.busy for t in trace.robots.values())
    assert sorted(world.delivered) == ["apple", "sponge"]
    assert 0 < trace.makespan < busy
    assert trace.makespan == max(t.busy for t in trace.robots.values())


def test_object_not_where_knowledge_says(tmp_path: Path) -> None:
    world, seqs, ex = _setup(tmp_path)
    seqs["r2"].add(make_subtasks(["cup"])[0])  # knowledge says bathroom; it is in the bedroom
    trace = ex.run(seqs)
    args = [(s.skill, s.argument, s.outcome.value) for s in trace.robots["r2"].steps]
    assert args[0] == ("navigation", "b_bath", "succeeded")
    assert ("object_detection", "cup", "failed") in args
    assert ("navigation", "b_bed", "succeeded") in args
    assert world.delivered == ["cup"]


def test_retries_after_failures(tmp_path: Path) -> None:
    _world, seqs, ex = _setup(tmp_path, failure={"pick": 0.6})
    seqs["r1"].add(make_subtasks(["apple"])[0])
    steps = ex.run(seqs).robots["r1"].steps
    picks = [s for s in steps if s.skill == "pick"]
    assert len(picks) > 1 and picks[0].outcome.value == "failed"


def test_unreachable_room_then_next_place(tmp_path: Path) -> None:
    _world, seqs, ex = _setup(tmp_path, faults=["r2:block:b_bath"])
    seqs["r2"].add(make_subtasks(["sponge"])[0])
    trace = ex.run(seqs)
    steps = trace.robots["r2"].steps
    assert [s.reason for s in steps[:3]] == ["unreachable: path to b_bath is blocked"] * 3
    assert (steps[3].skill, steps[3].argument) == ("navigation", "b_hall")  # tie: nearest
    res = seqs["r2"].results()[0]
    assert res.status is SubtaskStatus.FAILED and "b_bath" not in res.places_tried


def test_halted_robot_hands_over_unfinished_subtasks(tmp_path: Path) -> None:
    world, seqs, ex = _setup(tmp_path, faults=["r1:halt-at-step:1"])
    apple, sponge = make_subtasks(["apple", "sponge"])
    seqs["r1"].add(apple)
    seqs["r1"].add(sponge)

    def reallocate(robot: str, left: list[Subtask]) -> dict[str, list[Subtask]]:
        return {"r2": left}

    trace = ex.run(seqs, reallocate)
    assert trace.robots["r1"].halted
    assert [r["object"] for r in trace.reallocations] == ["apple", "sponge"]
    assert "sponge" in world.delivered and "apple" not in world.delivered


def test_call_outside_the_skill_set_is_never_executed(tmp_path: Path) -> None:
    _world, _seqs, ex = _setup(tmp_path)
    ex.skills = {"r1": frozenset({Skill.NAVIGATION}), "r2": frozenset(Skill)}
    out = ex._execute("r1", SkillCall(skill=Skill.PICK, argument="apple"))
    assert not out.ok and "not a skill of r1" in (out.reason or "")
