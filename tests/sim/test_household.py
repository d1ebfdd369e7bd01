"""The simulated household: zones, detection only where the object is, carrying, faults."""

from __future__ import annotations

from pathlib import Path

import pytest

from helpers import tiny_scenario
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
