"""Fault specs: halt-at-step counts from 1, odd digits and unknown rooms are one-line usage errors."""

from __future__ import annotations

from pathlib import Path

import pytest

from helpers import tiny_scenario
from onsite.core.skills import Skill, SkillCall
from onsite.errors import UsageError
from onsite.sim.faults import FAULT_FORMS, fault_forms, parse_fault, parse_faults
from onsite.sim.household import SimulatedHousehold


def _calls_until_halt(tmp_path: Path, spec: str) -> int:
    """How many skill calls r1 makes before the one that reports the halt."""
    world = SimulatedHousehold(tiny_scenario(tmp_path), faults=parse_faults([spec], tiny_scenario(tmp_path)))
    r1 = world.robot("r1")
    for n in range(1, 20):
        if r1.act(SkillCall(skill=Skill.NAVIGATION, argument="a_hall")).halted:
            return n - 1
    raise AssertionError("never halted")


@pytest.mark.parametrize("step", [1, 2, 5])
def test_halt_at_step_n_halts_at_step_n(tmp_path: Path, step: int) -> None:
    assert _calls_until_halt(tmp_path, f"r1:halt-at-step:{step}") == step - 1


@pytest.mark.parametrize("arg", ["²", "٣", "0", "-1", "1.5", "", "99999999", "3 "])
def test_halt_at_step_takes_a_whole_number_from_1(arg: str) -> None:
    with pytest.raises(UsageError, match="whole number from 1") as err:
        parse_fault(f"r1:halt-at-step:{arg}", ["r1", "r2"])
    assert "\n" not in str(err.value)


def test_blocked_room_must_be_in_the_robots_zone(tmp_path: Path) -> None:
    sc = tiny_scenario(tmp_path)
    assert parse_faults(["r2:block:b_bath"], sc)[0].arg == "b_bath"
    for spec, room in [("r2:block:nowhere", "nowhere"), ("r2:block:a_den", "a_den")]:
        with pytest.raises(UsageError, match=f"'{room}' is not a room of r2's zone; block one of "
                                             "b_hall, b_bath, b_bed"):
            parse_faults([spec], sc)


def test_a_robot_id_with_a_line_break_stays_one_line() -> None:
    with pytest.raises(UsageError) as err:
        parse_fault("r1\nr2:halt-after-pick", ["r1", "r2"])
    assert "\n" not in str(err.value) and "\\n" in str(err.value)


def test_fault_forms_come_from_the_registry_and_an_unknown_kind_is_named() -> None:
    assert fault_forms() == ["ROBOT:halt-after-pick", "ROBOT:halt-at-step:N", "ROBOT:block:ROOM"]
    assert ", ".join(fault_forms()) == FAULT_FORMS
    with pytest.raises(UsageError, match=r"bad fault 'r1:hlat-after-pick': unknown fault "
                                         r"'hlat-after-pick' \(did you mean 'halt-after-pick'\?\)"
                       ) as err:
        parse_fault("r1:hlat-after-pick", ["r1", "r2"])
    assert err.value.param == "fault" and "--" not in str(err.value)
