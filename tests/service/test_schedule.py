"""Choosing the robot expected to finish first counting queued work (one stage, no server): a
subtask moves from a robot with work queued to one as likely to succeed that ends sooner, saying
so; with nothing queued the planner's choice stands."""

from __future__ import annotations

import onsite
from onsite.knowledge import ObjectPresence
from onsite.pipeline import allocate
from onsite.scenario import Scenario
from onsite.service.planning import first_to_finish


def _both_know_the_apple(house: Scenario) -> onsite.PlanningContext:
    tables = onsite.resolve_knowledge("paper_tables", house)
    robot2 = tables["robot2"]
    first = robot2.place_names()[0]
    seen = ObjectPresence(marginal=1.0, presence={first: 1.0})
    tables["robot2"] = robot2.model_copy(update={"objects": {**robot2.objects, "apple": seen}})
    return onsite.planning_view(house.reported_site(), tables)


def _planned(ctx: onsite.PlanningContext) -> tuple[list[onsite.Subtask], onsite.Allocation]:
    planner = onsite.make_planner("grounded")
    decomposition = planner.decompose("Find the apple.", ctx)
    return decomposition.subtasks, allocate(planner, decomposition.subtasks, ctx)


def test_a_subtask_goes_to_the_robot_that_finishes_first_counting_its_queue(house: Scenario) -> None:
    ctx = _both_know_the_apple(house)
    subtasks, allocation = _planned(ctx)
    chosen = allocation["s1"].robot
    other = ({"robot1", "robot2"} - {chosen}).pop()
    moved = first_to_finish(subtasks, allocation, ctx, {chosen: 1e4})
    assert moved["s1"].robot == other
    assert "expected to finish it first counting queued work" in moved["s1"].reason
    assert f"the planner chose {chosen}" in moved["s1"].reason
    assert first_to_finish(subtasks, allocation, ctx, {}) == allocation
    assert first_to_finish(subtasks, allocation, ctx, {chosen: 1.0})["s1"].robot == chosen
