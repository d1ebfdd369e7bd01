"""The efficiency study: execution metrics and the oracle and single-robot references."""

from __future__ import annotations

from pathlib import Path

from helpers import tiny_knowledge, tiny_scenario
from onsite.bench.efficiency import run_efficiency, run_task, summarize_efficiency, travel_distance
from onsite.bench.oracle import OraclePlanner, SingleRobotPlanner, truth_knowledge
from onsite.bench.tables import efficiency_rows
from onsite.bench.tasks import Task, generate_tasks
from onsite.knowledge import KnowledgeSet
from onsite.pipeline import run_simulated
from onsite.planning.planners.registry import make_planner
from onsite.scenario import Scenario

CUP = Task(id="c", type="random", instruction="find the cup", objects=["cup"])
BOTH = Task(id="b", type="mixed", instruction="find the apple and the cup", objects=["apple", "cup"])


def test_travel_is_door_graph_metres_of_successful_moves(tmp_path: Path) -> None:
    sc = tiny_scenario(tmp_path)
    result = run_simulated("find the cup", sc, tiny_knowledge(), make_planner("grounded"))
    # r2: b_hall -> b_bath (2 m, cup not there) -> b_bed (2 m) -> b_hall (4 m)
    assert result.success and travel_distance(result, sc) == 8.0


def test_the_oracle_goes_straight_to_the_true_room(tmp_path: Path) -> None:
    sc = tiny_scenario(tmp_path)
    grounded = run_task(CUP, 0, "grounded", 0, sc, tiny_knowledge())
    oracle = run_task(CUP, 0, "oracle", 0, sc, tiny_knowledge())
    assert grounded.success and oracle.success
    assert oracle.travel == grounded.travel == 8.0  # b_bath lies on the way to b_bed
    assert oracle.skill_calls < grounded.skill_calls and oracle.makespan < grounded.makespan


def test_truth_knowledge_is_each_zone_s_objects_at_their_rooms(tmp_path: Path) -> None:
    sc = tiny_scenario(tmp_path)
    truth = truth_knowledge(sc)
    assert truth["r2"].ranked_places("cup") == [("b_bed", 1.0)]
    assert not truth["r1"].knows("cup") and truth["r1"].knows("apple")
    assert OraclePlanner(sc).llm_usage()["calls"] == 0


def test_a_single_robot_does_only_what_it_can_reach(tmp_path: Path) -> None:
    sc = tiny_scenario(tmp_path)
    record = run_task(BOTH, 0, "single_robot", 0, sc, tiny_knowledge())
    assert not record.success and record.delivered in (["apple"], ["cup"])
    result = run_simulated("find the cup and the sponge", sc, tiny_knowledge(), SingleRobotPlanner(sc))
    assert set(result.delivered) == {"cup", "sponge"} and not result.robots["r1"].steps


def test_summary_and_ratios(house: Scenario, tables: KnowledgeSet) -> None:
    tasks = generate_tasks(house, 0)[18:24]  # two single-object, four two-object tasks
    records = run_efficiency(house, tables, ["grounded"], {0: tasks})
    summary = summarize_efficiency(records)
    assert list(summary) == ["grounded", "single_robot", "oracle"]
    assert summary["oracle"]["completion"] == 1.0 == summary["grounded"]["completion"]
    assert summary["single_robot"]["completion"] < 1.0
    assert summary["grounded"]["vs_oracle"]["makespan"] == 1.0  # the tables' best rooms are true
    _headers, rows = efficiency_rows(summary)
    assert len(rows) == 3 and rows[-1][-1] == "-"
