"""A fleet run's expected seconds are in its clock: each robot's simulated ones times its time scale."""

from __future__ import annotations

import re
from types import SimpleNamespace
from typing import Any

import pytest

from onsite.cli.render import allocation_table, console
from onsite.fleet.run.coordinator import in_wall_seconds
from onsite.knowledge_sets import resolve_knowledge
from onsite.pipeline import run_simulated
from onsite.planning.planners.registry import make_planner
from onsite.scenario import load_scenario


def test_expected_seconds_are_scaled_per_robot_and_shown_as_such() -> None:
    sc = load_scenario("paper_house")
    run = run_simulated("Could you please find an apple and a banana?", sc,
                        resolve_knowledge("learned", sc, seed=0), make_planner("optimal", seed=0),
                        seed=0)
    infos: Any = {"robot1": SimpleNamespace(time_scale=0.1), "robot2": SimpleNamespace(time_scale=0.5)}
    wall = in_wall_seconds(run, infos).model_copy(update={"clock": "wall"})
    for field in ("allocation", "initial_allocation"):
        before, after = getattr(run, field), getattr(wall, field)
        assert before and set(before) == set(after)
        for sid, a in before.items():
            assert a.expected_cost is not None
            scale = infos[a.robot].time_scale
            assert after[sid].expected_cost == round(a.expected_cost * scale, 3)
            assert after[sid].robot == a.robot and quoted(a.reason)  # optimal quotes its seconds
            assert quoted(after[sid].reason) == pytest.approx(
                [x * scale for x in quoted(a.reason)], rel=5e-3, abs=5e-3)  # 3 digits kept
    with console.capture() as shown:
        console.print(allocation_table(wall))
    text = shown.get()
    assert "expected s" in text and "(simulated)" not in text
    assert all(f"{a.expected_cost:.1f}" in text for a in wall.allocation.values())


def quoted(reason: str) -> list[float]:
    """The seconds a reason quotes ("... 58 s at success 0.83")."""
    return [float(x) for x in re.findall(r"(\d+(?:\.\d+)?) s\b", reason)]
