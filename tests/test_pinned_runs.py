"""Regression: runs in simulated time give the same traces, makespans and results as pinned.

The pins were made before the executor became asynchronous (and checked equal to the earlier,
heap-based executor's output); any change to them must be deliberate.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest

from onsite.knowledge_sets import resolve_knowledge
from onsite.pipeline import run_simulated
from onsite.planning.planners.registry import make_planner
from onsite.scenario import load_scenario
from onsite.sim.faults import parse_fault

PINS = Path(__file__).parent / "fixtures" / "pinned"
CASES: dict[str, tuple[str, str, str, int, list[str]]] = {
    "demo_grounded": ("Could you please find an apple and a banana?", "paper_house", "grounded", 0, []),
    "realloc_grounded": ("find the towel, the coffee and the cup", "paper_house", "grounded", 0,
                         ["robot1:halt-after-pick"]),
    "random_seed3": ("Bring the apple, the banana, the cup and the towel", "paper_house", "random", 3, []),
    "arena_halt": ("find the water bottle, the bag and the cushion", "robocup_arena", "grounded", 0,
                   ["robot1:halt-at-step:5"]),
    "arena_both_fail": ("find the water bottle, the bag, the cushion and the cup", "robocup_arena",
                        "random", 1, ["robot2:halt-after-pick"]),
}


def _run(name: str) -> dict[str, Any]:
    instruction, scenario, planner, seed, faults = CASES[name]
    sc = load_scenario(scenario)
    result = run_simulated(instruction, sc, resolve_knowledge("learned", sc, seed=seed),
                           make_planner(planner, seed=seed), knowledge_name="learned", seed=seed,
                           faults=[parse_fault(f, list(sc.robots)) for f in faults])
    out: dict[str, Any] = json.loads(result.model_dump_json())
    out.pop("llm"), out.pop("events")
    return out


@pytest.mark.parametrize("name", list(CASES))
def test_simulated_run_matches_its_pin(name: str) -> None:
    pinned = json.loads((PINS / "runs.json").read_text())[name]
    assert _run(name) == pinned


@pytest.mark.slow
def test_readme_demo_matches_its_pin() -> None:
    """The README demo (hybrid planner, embedded model): same allocation, traces and makespan."""
    from onsite.language import make_model

    pinned = json.loads((PINS / "demo_hybrid.json").read_text())
    sc = load_scenario("paper_house")
    planner = make_planner("hybrid", seed=0, model=make_model("local", cache=False))
    result = run_simulated(pinned["instruction"], sc, resolve_knowledge("learned", sc, seed=0),
                           planner, knowledge_name="learned", seed=0)
    got = json.loads(result.model_dump_json())
    for key in ("subtasks", "robots", "results", "delivered", "undelivered", "makespan"):
        assert got[key] == pinned[key], key
    assert {s: a["robot"] for s, a in got["allocation"].items()} == {
        s: a["robot"] for s, a in pinned["allocation"].items()}
