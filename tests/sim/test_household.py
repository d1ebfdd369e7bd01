"""The simulated household: zones, detection only where the object is, carrying, faults."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest

from helpers import knowledge_for, tiny_scenario, tiny_scenario_dict, write_scenario
from onsite.core.skills import Skill, SkillCall
from onsite.errors import UsageError
from onsite.sim.faults import parse_fault
from onsite.sim.household import SimulatedHousehold


def call(skill: str, arg: str) -> SkillCall:
    return SkillCall(skill=Skill(skill), argument=arg)


def test_retrieval_delivers_and_takes_simulated_time(tmp_path: Path) -> None:
    world = SimulatedHousehold(tiny_scenario(tmp_path))
    r1 = world.robot("r1")
    nav = r1.act(call("navigation", "a_den"))
    assert nav.ok and nav.duration == pytest.approx(2.0 + 4.0)  # base + 4 m at 1 m/s
    assert r1.act(call("object_detection", "apple")).ok
    assert r1.act(call("pick", "apple")).ok
    assert world.location["apple"] == "carried by r1"
    assert r1.act(call("navigation", "a_hall")).ok
    assert r1.act(call("place", "a_hall")).ok
    assert world.delivered == ["apple"]


def test_detection_only_where_the_object_is(tmp_path: Path) -> None:
    r1 = SimulatedHousehold(tiny_scenario(tmp_path)).robot("r1")
    r1.act(call("navigation", "a_kitchen"))
    out = r1.act(call("object_detection", "apple"))
    assert not out.ok and out.reason == "object not detected"
    assert r1.act(call("pick", "apple")).reason == "object not detected here"


def test_zone_is_enforced(tmp_path: Path) -> None:
    r1 = SimulatedHousehold(tiny_scenario(tmp_path)).robot("r1")
    out = r1.act(call("navigation", "b_bath"))
    assert not out.ok and "outside this robot's zone" in (out.reason or "")
    assert r1.act(call("navigation", "garage")).reason == "unknown place garage"


def test_place_words_resolve_to_rooms(tmp_path: Path) -> None:
    world = SimulatedHousehold(tiny_scenario(tmp_path))
    assert world.resolve_place("r1", "sink") == "a_kitchen"


def test_failures_are_seeded(tmp_path: Path) -> None:
    sc = tiny_scenario(tmp_path, failure={"pick": 0.5})

    def picks(seed: int) -> list[bool]:
        r = SimulatedHousehold(sc, seed=seed).robot("r1")
        r.act(call("navigation", "a_den"))
        r.act(call("object_detection", "apple"))
        out = []
        for _ in range(6):
            ok = r.act(call("pick", "apple")).ok
            out.append(ok)
            if ok:
                r.act(call("place", "a_den"))
                r.act(call("object_detection", "apple"))
        return out

    assert picks(1) == picks(1)
    assert any(picks(s) != picks(1) for s in range(2, 8))


def test_halt_after_pick_and_blocked_room(tmp_path: Path) -> None:
    sc = tiny_scenario(tmp_path)
    faults = [parse_fault("r1:halt-after-pick", ["r1", "r2"]), parse_fault("r2:block:b_bath", ["r1", "r2"])]
    world = SimulatedHousehold(sc, faults=faults)
    r1, r2 = world.robot("r1"), world.robot("r2")
    for c in [call("navigation", "a_den"), call("object_detection", "apple"), call("pick", "apple")]:
        assert r1.act(c).ok
    out = r1.act(call("navigation", "a_hall"))
    assert out.halted and not out.ok
    assert r1.act(call("navigation", "a_hall")).halted
    assert "blocked" in (r2.act(call("navigation", "b_bath")).reason or "")


@pytest.mark.parametrize("spec", ["r9:halt-after-pick", "r1:explode", "r1:block", "r1"])
def test_bad_fault_specs(spec: str) -> None:
    with pytest.raises(UsageError, match="halt-after-pick"):
        parse_fault(spec, ["r1", "r2"])


def _fleet_scenario(tmp_path: Path) -> Any:
    from onsite.scenario import load_scenario

    data = tiny_scenario_dict()
    data["objects"].append({"id": "pear", "room": "a_den"})
    data["robots"] = [{"id": "r1", "zone": "A", "start": "a_hall", "capacity": 2, "speed": 2.0},
                      {"id": "r2", "zone": "A", "start": "a_hall"},
                      {"id": "eye", "zone": "A", "start": "a_hall",
                       "skills": ["navigation", "object_detection"]}]
    return load_scenario(write_scenario(tmp_path, data, "fleet.yaml"))


def test_capacity_holds_several_objects_and_places_them_in_turn(tmp_path: Path) -> None:
    world = SimulatedHousehold(_fleet_scenario(tmp_path))
    r1, r2 = world.robot("r1"), world.robot("r2")
    for r in (r1, r2):
        assert r.act(call("navigation", "a_den")).ok
    for obj in ("apple", "pear"):
        assert r1.act(call("object_detection", obj)).ok and r1.act(call("pick", obj)).ok
    assert r1.held == ["apple", "pear"]
    r2.act(call("object_detection", "apple"))
    assert not r2.act(call("pick", "apple")).ok  # shared zone: r1 already carries it
    assert r1.act(call("navigation", "a_hall")).ok
    assert r1.act(call("place", "a_hall")).ok and r1.act(call("place", "a_hall")).ok
    assert world.delivered == ["apple", "pear"]


def test_capacity_one_is_the_default(tmp_path: Path) -> None:
    r2 = SimulatedHousehold(_fleet_scenario(tmp_path)).robot("r2")
    r2.act(call("navigation", "a_den"))
    for obj in ("apple", "pear"):
        r2.act(call("object_detection", obj))
    assert r2.act(call("pick", "apple")).ok
    assert "hands full" in (r2.act(call("pick", "pear")).reason or "")


def test_per_robot_speed(tmp_path: Path) -> None:
    world = SimulatedHousehold(_fleet_scenario(tmp_path))
    fast = world.robot("r1").act(call("navigation", "a_den")).duration
    slow = world.robot("r2").act(call("navigation", "a_den")).duration
    assert fast == pytest.approx(2.0 + 4.0 / 2.0) and slow == pytest.approx(2.0 + 4.0 / 1.0)


def test_a_scout_cannot_pick(tmp_path: Path) -> None:
    from onsite.context import planning_view
    from onsite.execution.executor import Executor
    from onsite.planning.sequence.grounded import GroundedSequencer
    from onsite.planning.types import make_subtasks

    sc = _fleet_scenario(tmp_path)
    ks = {r: knowledge_for(r, ["a_hall", "a_kitchen", "a_den"], {"apple": (0.2, {"a_den": 1.0})})
          for r in sc.robots}
    ctx = planning_view(sc.site, ks)
    assert set(ctx.active()) == {"r1", "r2"}  # a scout takes no retrieval subtask
    seq = GroundedSequencer(ctx.robots["eye"])
    seq.add(make_subtasks(["apple"])[0])
    world = SimulatedHousehold(sc)
    trace = Executor({"eye": world.robot("eye")}, {"eye": ctx.robots["eye"].skills}).run({"eye": seq})
    picks = [s for s in trace.robots["eye"].steps if s.skill == "pick"]
    assert picks and all("not a skill of eye" in (s.reason or "") for s in picks)
    assert "apple" not in world.delivered
