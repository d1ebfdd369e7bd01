"""Grounded and random allocation."""

from __future__ import annotations

from pathlib import Path

from helpers import tiny_knowledge, tiny_scenario
from onsite.context import planning_view
from onsite.knowledge_sets import paper_tables
from onsite.planning.allocate.grounded import allocate_grounded, allocate_random
from onsite.planning.types import make_subtasks
from onsite.scenario import load_scenario


def test_highest_marginal_wins(tmp_path: Path) -> None:
    ctx = planning_view(tiny_scenario(tmp_path).site, tiny_knowledge())
    alloc = allocate_grounded(make_subtasks(["apple", "sponge"]), ctx)
    assert alloc["s1"].robot == "r1" and alloc["s1"].scores == {"r1": 0.2, "r2": 0.01}
    assert alloc["s2"].robot == "r2" and not alloc["s2"].unknown
    assert "marginal 0.200" in alloc["s1"].reason


def test_unknown_object_goes_to_least_loaded(tmp_path: Path) -> None:
    ctx = planning_view(tiny_scenario(tmp_path).site, tiny_knowledge())
    alloc = allocate_grounded(make_subtasks(["sponge", "pear"]), ctx)
    assert alloc["s2"].unknown and alloc["s2"].robot == "r1"
    assert "no robot has seen pear" in alloc["s2"].reason


def test_halted_robot_gets_nothing(tmp_path: Path) -> None:
    ctx = planning_view(tiny_scenario(tmp_path).site, tiny_knowledge()).without("r1")
    alloc = allocate_grounded(make_subtasks(["apple"]), ctx)
    assert alloc["s1"].robot == "r2"


def test_paper_tables_allocate_every_object_to_its_floor() -> None:
    s = load_scenario("paper_house")
    ctx = planning_view(s.site, paper_tables())
    objects = list(s.objects)
    alloc = allocate_grounded(make_subtasks(objects), ctx)
    for st in make_subtasks(objects):
        assert alloc[st.id].robot in s.robots_reaching(s.objects[st.object].room)


def test_random_is_balanced_and_seeded() -> None:
    ctx = planning_view(load_scenario("paper_house").site, paper_tables())
    subtasks = make_subtasks(["apple", "banana", "cup", "bowl"])
    a = allocate_random(subtasks, ctx, seed=3)
    assert a == allocate_random(subtasks, ctx, seed=3)
    robots = [x.robot for x in a.values()]
    assert robots.count("robot1") == robots.count("robot2") == 2
    singles = {allocate_random(subtasks[:1], ctx, seed=s)["s1"].robot for s in range(20)}
    assert singles == {"robot1", "robot2"}
