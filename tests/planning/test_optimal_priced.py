"""The optimal planner prices candidate allocations by imagined runs of its own execution and
keeps the cheapest; idle robots look out for objects others search in vain."""

from __future__ import annotations

from functools import partial
from pathlib import Path

import numpy as np
import pytest

from helpers import knowledge_for, tiny_scenario_dict, write_scenario
from onsite.bench.fleet import fleet_tasks, fleet_worlds
from onsite.context import PlanningContext, planning_view
from onsite.pipeline import run_simulated
from onsite.planning.allocate.grounded import allocate_grounded
from onsite.planning.planners.optimal import DEFAULT, Imagination, OptimalPlanner, _Pricing
from onsite.planning.planners.rollout import ImaginedRobot, _Loop, imagined_run
from onsite.planning.types import Allocation, Assignment, Subtask
from onsite.scenario import Scenario, load_scenario

SITE = "generated:4"  # 4 robots (two zones each shared by two), 16 rooms, synthetic knowledge


def _site(seed: int) -> tuple[Scenario, PlanningContext, list[list[Subtask]]]:
    (sc, ks), = fleet_worlds(SITE, "learned", seed).values()
    ctx = planning_view(sc.reported_site(), ks)
    planner = OptimalPlanner(seed=seed)
    tasks = [planner.decompose(t.instruction, ctx).subtasks for t in fleet_tasks(sc, 2, seed)]
    return sc, ctx, tasks


def test_an_imagined_run_in_the_true_world_is_the_simulated_run() -> None:
    (sc, ks), = fleet_worlds(SITE, "learned", 0).values()
    for task in fleet_tasks(sc, 2, 0):
        planner = OptimalPlanner(seed=0, imagination=Imagination(worlds=2, evaluations=4))
        run = run_simulated(task.instruction, sc, ks, planner, seed=0)
        ctx = planning_view(sc.reported_site(), ks)
        world = {st.object: sc.objects[st.object].room for st in run.subtasks}
        sequencers = partial(planner.imagined, run.subtasks, ctx)
        imagined = imagined_run(sequencers, run.initial_allocation, run.subtasks, ctx,
                                planner.settings.model, world, 0)
        assert imagined == pytest.approx(run.makespan, abs=0.01)


@pytest.mark.parametrize("seed", [0, 1])
def test_the_kept_allocation_is_never_expected_worse_than_the_default(seed: int) -> None:
    _, ctx, tasks = _site(seed)
    planner = OptimalPlanner(seed=seed, imagination=Imagination(worlds=4, evaluations=8))
    for subtasks in tasks:
        kept = planner.allocate(subtasks, ctx)
        pricing = _Pricing(planner, subtasks, ctx)
        assert pricing.score(kept) <= pricing.score(allocate_grounded(subtasks, ctx)) + 1e-9
        assert all("imagined runs" in a.reason for a in kept.values())


def test_the_default_is_kept_and_said_when_the_solvers_plan_is_worse() -> None:
    _, ctx, tasks = _site(0)
    subtasks = tasks[0]
    default = allocate_grounded(subtasks, ctx)
    one = next(iter(default.values())).robot
    lopsided: Allocation = {st.id: Assignment(robot=one, reason="all on one robot")
                            for st in subtasks}
    planner = OptimalPlanner(seed=0, imagination=Imagination(worlds=4, evaluations=2))
    kept = planner.priced(subtasks, ctx, lopsided, default)
    assert {s: a.robot for s, a in kept.items()} == {s: a.robot for s, a in default.items()}
    assert all(a.reason.startswith(f"{DEFAULT} allocation kept") and "the solver's" in a.reason
               for a in kept.values())


def test_an_idle_robot_finds_what_another_searches_in_vain(tmp_path: Path) -> None:
    data = tiny_scenario_dict()  # r1 alone in zone A, r2 alone in zone B
    sc = load_scenario(write_scenario(tmp_path, data))
    places = {"r1": ["a_hall", "a_kitchen", "a_den"], "r2": ["b_hall", "b_bath", "b_bed"]}
    ks = {r: knowledge_for(r, ps, {}) for r, ps in places.items()}  # nobody has seen the cup
    ctx = planning_view(sc.reported_site(), ks)
    planner = OptimalPlanner(seed=0)
    subtasks = planner.decompose("bring the cup", ctx).subtasks
    given: Allocation = {subtasks[0].id: Assignment(robot="r1", reason="given")}
    sequencers, adapter = planner.imagined(subtasks, ctx, given)
    world = {"cup": sc.objects["cup"].room}  # in zone B
    robots = {r: ImaginedRobot(v, world, np.random.default_rng(0), planner.settings.model, [])
              for r, v in ctx.robots.items()}
    _Loop(sequencers, robots, adapter).run()
    done = {r.subtask: r for s in sequencers.values() for r in s.results()}
    assert done[subtasks[0].id].robot == "r2" and done[subtasks[0].id].status.value == "delivered"
