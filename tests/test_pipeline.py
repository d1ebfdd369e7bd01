"""One instruction end to end on paper_house."""

from __future__ import annotations

from pathlib import Path

import pytest

from helpers import tiny_knowledge, tiny_scenario
from onsite.knowledge_sets import paper_tables
from onsite.pipeline import Plan, run_simulated
from onsite.planning.planners.registry import make_planner
from onsite.planning.types import DecompositionStatus
from onsite.runs import RunHooks
from onsite.scenario import load_scenario
from onsite.sim.faults import parse_fault


def test_apple_and_banana_in_parallel() -> None:
    s = load_scenario("paper_house")
    r = run_simulated("Could you please find an apple and a banana?", s, paper_tables(),
                        make_planner("grounded"), seed=0)
    assert r.success and sorted(r.delivered) == ["apple", "banana"]
    assert {st.object: r.allocation[st.id].robot for st in r.subtasks} == {
        "apple": "robot1", "banana": "robot2"}
    busy = sum(t.busy for t in r.robots.values())
    assert r.makespan < busy
    assert r.llm["calls"] == r.llm["prompt_tokens"] == r.llm["completion_tokens"] == 0


def test_halted_robot_is_reported_with_what_was_left() -> None:
    s = load_scenario("paper_house")
    fault = parse_fault("robot1:halt-after-pick", list(s.robots))
    plans: list[Plan] = []
    r = run_simulated("find the towel, the coffee and the cup", s, paper_tables(),
                        make_planner("grounded"), seed=0, faults=[fault], hooks=RunHooks(plan=plans.append))
    assert [p.halted for p in plans] == ["", "robot1"]
    assert plans[0].allocation == r.initial_allocation and plans[-1].allocation == r.allocation
    assert plans[0].instruction == r.instruction and plans[0].decomposition.subtasks == r.subtasks
    assert r.halted == ["robot1"] and not r.success
    assert "towel" in r.undelivered and "cup" in r.delivered
    # coffee was handed over to robot2, which cannot reach 1F: it fails, the run still ends
    assert any(re.object == "coffee" and re.to == "robot2" for re in r.reallocations)
    coffee = next(res for res in r.results if res.object == "coffee")
    assert coffee.robot == "robot2" and coffee.status == "failed"


def test_no_known_object() -> None:
    s = load_scenario("paper_house")
    r = run_simulated("water the plants", s, paper_tables(), make_planner("grounded"))
    assert r.status is DecompositionStatus.NO_KNOWN_OBJECTS and not r.success
    assert r.makespan == 0 and r.notes


def test_random_planner_is_seeded() -> None:
    s = load_scenario("paper_house")
    runs = [run_simulated("find the apple", s, paper_tables(), make_planner("random", seed=k),
                            seed=k) for k in range(8)]
    robots = {r.allocation["s1"].robot for r in runs}
    assert robots == {"robot1", "robot2"}
    again = run_simulated("find the apple", s, paper_tables(), make_planner("random", seed=3),
                            seed=3)
    assert again.model_dump() == runs[3].model_dump()


@pytest.mark.parametrize("planner", ["grounded", "random", "optimal"])
def test_every_allocation_reports_expected_cost_and_success(tmp_path: Path, planner: str) -> None:
    sc = tiny_scenario(tmp_path)
    result = run_simulated("bring the apple and the sponge", sc, tiny_knowledge(),
                           make_planner(planner))
    assert result.allocation
    for a in result.allocation.values():
        assert a.expected_cost is not None and a.expected_cost > 0
        assert a.success_probability is not None and 0 < a.success_probability <= 1
