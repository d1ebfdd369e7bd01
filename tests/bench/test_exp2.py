"""Experiment 2 on the RoboCup-style arena: the scenario, the run, and the robot1 incident."""

from __future__ import annotations

import pytest

from onsite.bench.exp2 import EXP2_INSTRUCTION, run_exp2
from onsite.bench.oracle import truth_knowledge
from onsite.knowledge import KnowledgeSet
from onsite.knowledge_sets import resolve_knowledge
from onsite.planning.planners.registry import make_planner
from onsite.scenario import Scenario
from onsite.sim.faults import parse_fault

EXPLICIT = "bring the bag, the snacks, the water bottle and the fruit juice"


@pytest.fixture(scope="module")
def learned(arena: Scenario) -> KnowledgeSet:
    return resolve_knowledge("learned", arena, seed=0)


def test_the_arena(arena: Scenario) -> None:
    assert set(arena.zones["A"].rooms) & set(arena.zones["B"].rooms) == {"gather"}
    assert all(z.gather == "gather" for z in arena.zones.values())
    assert {"bag", "snacks", "water_bottle", "fruit_juice", "cup"} <= set(arena.objects)
    assert len(arena.objects) >= 17 and all(o.aliases for o in arena.objects.values())
    assert arena.robots_reaching("gather") == ["robot1", "robot2"]


def test_an_explicit_run_delivers_everything_in_parallel(arena: Scenario, learned: KnowledgeSet) -> None:
    report = run_exp2(arena, learned, make_planner("grounded"), instruction=EXPLICIT, seed=0,
                      config={"knowledge": "learned"})
    assert report.inferred == ["bag", "snacks", "water_bottle", "fruit_juice"]
    assert report.allocated == {"robot1": ["bag", "snacks"], "robot2": ["water_bottle", "fruit_juice"]}
    assert report.result.success and report.result.makespan > 0
    assert report.config["instruction"] == EXPLICIT and report.config["seed"] == 0
    robot2 = [(s.skill, s.argument) for s in report.result.robots["robot2"].steps if s.outcome == "succeeded"]
    assert robot2[:5] == [("navigation", "kitchen"), ("object_detection", "water_bottle"),
                          ("pick", "water_bottle"), ("navigation", "gather"), ("place", "gather")]


def test_the_halt_after_pick_incident(arena: Scenario) -> None:
    fault = parse_fault("robot1:halt-after-pick", list(arena.robots))
    report = run_exp2(arena, truth_knowledge(arena), make_planner("grounded"), instruction=EXPLICIT,
                      faults=[fault])
    r = report.result
    assert r.halted == ["robot1"] and "bag" in r.undelivered
    assert {"water_bottle", "fruit_juice"} <= set(r.delivered) and not r.success
    assert report.allocated["robot1"] == ["bag", "snacks"]  # as first allocated
    assert report.config["faults"] == ["robot1:halt-after-pick"]


def test_the_grounded_planner_says_the_sentence_names_no_object(arena: Scenario) -> None:
    report = run_exp2(arena, truth_knowledge(arena), make_planner("grounded"))
    assert report.config["instruction"] == EXP2_INSTRUCTION
    assert report.result.status == "no_known_objects" and report.inferred == []
