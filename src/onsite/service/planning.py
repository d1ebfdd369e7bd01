"""A task's plan: made from what the live robots report and the world as it is now (objects
delivered or being fetched left out), each subtask to the robot expected to finish it first
counting the work queued for it; or why the task is refused."""

from __future__ import annotations

import asyncio
from collections.abc import Mapping
from dataclasses import dataclass

from onsite.context import PlanningContext, planning_view
from onsite.core.tasks import Subtask
from onsite.errors import UsageError
from onsite.language import ChatModel
from onsite.planning import Allocation, Assignment, Decomposition, DecompositionStatus, PlannerProtocol
from onsite.planning.allocate.cost import CostModel, estimate
from onsite.planning.planners.registry import make_planner, planner_names
from onsite.runs.runner import plan
from onsite.service.household import Lookout
from onsite.service.tasks import Task, TaskPlan


@dataclass(frozen=True)
class Planners:
    """The planners tasks name (``default`` when they name none), all on one model."""

    default: str
    model: ChatModel | None = None
    seed: int = 0

    def check(self, name: str | None) -> str:
        """The planner a task names, known; an unknown name is a usage error listing the known."""
        name = name or self.default
        if name not in planner_names():
            raise UsageError(f"unknown planner {name!r}: use one of {', '.join(planner_names())}",
                             param="planner")
        return name

    def make(self, name: str) -> PlannerProtocol:
        return make_planner(name, seed=self.seed, model=self.model)


async def plan_task(task: Task, lookout: Lookout, planners: Planners, backlog: Mapping[str, float],
                    claimed: Mapping[str, int]) -> tuple[TaskPlan | None, str]:
    """The task's plan (each subtask to the robot expected to finish it first counting the
    work queued for it, ``backlog``), and why it is refused ("" when it is not): nothing known
    asked for, every object asked for already delivered or being fetched by another task
    (``claimed``; those are left out of a task that asks for others too), a subtask no robot
    can take, no robot live."""
    site, knowledge = await lookout.knowledge()
    if not knowledge:
        return None, f"no robot is live on fleet {lookout.household.name}"
    ctx = planning_view(site, knowledge)
    planner = planners.make(task.planner)
    decomposition, allocation = await asyncio.to_thread(plan, task.instruction, ctx, planner)
    made = TaskPlan(decomposition=decomposition, allocation=first_to_finish(
        decomposition.subtasks, allocation, ctx, backlog))
    if decomposition.status is DecompositionStatus.NO_KNOWN_OBJECTS or not decomposition.subtasks:
        unresolved = f" ({', '.join(decomposition.unresolved)})" if decomposition.unresolved else ""
        notes = "; ".join(decomposition.notes)
        return made, (f"the instruction names no object the robots know{unresolved}"
                      + (f": {notes}" if notes else ""))
    world = await lookout.world()
    gone = {o: "already delivered by an earlier task" for o in (world.delivered if world else [])}
    gone.update({o: f"being fetched by task {t}" for o, t in claimed.items() if o not in gone})
    asked = [st.object for st in decomposition.subtasks]
    if all(o in gone for o in asked):
        return made, "; ".join(f"{o}: {gone[o]}" for o in asked)
    if any(o in gone for o in asked):
        made = _without(made, gone)
    left = [f"{st.id} ({st.object})" for st in made.decomposition.subtasks if st.id not in made.allocation]
    if left:
        return made, f"no live robot can take {', '.join(left)}"
    return made, ""


def first_to_finish(subtasks: list[Subtask], allocation: Allocation, ctx: PlanningContext,
                    backlog: Mapping[str, float], slack: float = 0.05) -> Allocation:
    """Each subtask given to a robot with work queued moves to another robot that knows its
    object, is about as likely to succeed (within ``slack``) and is expected to finish it first
    counting its own queued work (expected seconds); the reason says so, with the numbers."""
    queued = dict(backlog)
    out = dict(allocation)
    model = CostModel()
    for st in subtasks:
        chosen = out.get(st.id)
        if chosen is None or chosen.expected_cost is None:
            continue
        if queued.get(chosen.robot, 0.0) > 0:
            out[st.id] = _sooner(st, chosen, ctx, queued, model, slack)
        a = out[st.id]
        queued[a.robot] = queued.get(a.robot, 0.0) + (a.expected_cost or 0.0)
    return out


def _sooner(st: Subtask, chosen: Assignment, ctx: PlanningContext, queued: Mapping[str, float],
            model: CostModel, slack: float) -> Assignment:
    own = queued.get(chosen.robot, 0.0)
    best, end = chosen, own + (chosen.expected_cost or 0.0)
    for robot, view in sorted(ctx.active().items()):
        if robot == chosen.robot or not view.knowledge.knows(st.object):
            continue
        e = estimate(view, st.object, model)
        if e.success + slack < (chosen.success_probability or 0.0) or queued.get(robot, 0.0) + e.cost >= end:
            continue
        end = queued.get(robot, 0.0) + e.cost
        reason = (f"{robot} is expected to finish it first counting queued work ({queued.get(robot, 0.0):.0f}"
                  f" s queued + {e.cost:.0f} s, against {chosen.robot}'s {own:.0f} + "
                  f"{chosen.expected_cost:.0f} s); the planner chose {chosen.robot}: {chosen.reason}")
        best = Assignment(robot=robot, reason=reason, scores=chosen.scores, expected_cost=e.cost,
                          success_probability=e.success)
    return best


def _without(made: TaskPlan, gone: Mapping[str, str]) -> TaskPlan:
    """The plan without the subtasks whose objects are delivered or being fetched, saying so."""
    d = made.decomposition
    kept = [st for st in d.subtasks if st.object not in gone]
    note = "left out: " + "; ".join(f"{st.object}: {gone[st.object]}" for st in d.subtasks
                                   if st.object in gone)
    decomposition = Decomposition(subtasks=kept, status=d.status, unresolved=d.unresolved,
                                  notes=[*d.notes, note])
    ids = {st.id for st in kept}
    return TaskPlan(decomposition=decomposition,
                    allocation={k: a for k, a in made.allocation.items() if k in ids})
