"""Experiment 1 scoring: did decomposition and allocation send every target to a robot that can get it.

An instruction succeeds when decomposition yields exactly its target objects and every
target's subtask goes to a robot whose zone holds the object's true room (the paper's
criterion). Reads ground truth: only the benchmark may.
"""

from __future__ import annotations

from pydantic import BaseModel, Field

from onsite.bench.tasks import Task
from onsite.core.documents import JsonObject
from onsite.planning.types import Allocation, Decomposition
from onsite.scenario import Scenario


class TaskScore(BaseModel):
    """One task planned by one planner, and how it scored."""

    planner: str
    seed: int
    task_seed: int
    id: str
    type: str
    instruction: str
    objects: list[str]
    subtasks: list[dict[str, str]]
    allocation: dict[str, JsonObject]
    decomposition_exact: bool
    correct_subtasks: int
    success: bool
    llm: dict[str, int] = Field(default_factory=dict)
    seconds: float = 0.0


def correct_robots(scenario: Scenario, obj: str) -> list[str]:
    """Robots whose zone holds ``obj``'s true room."""
    return scenario.robots_reaching(scenario.objects[obj].room)


def score_task(task: Task, decomposition: Decomposition, allocation: Allocation,
               scenario: Scenario) -> tuple[bool, int, bool]:
    """(decomposition exact, targets allocated to a correct robot, success) for one task."""
    found = [st.object for st in decomposition.subtasks]
    exact = sorted(found) == sorted(task.objects) and len(set(found)) == len(found)
    correct = 0
    for obj in task.objects:
        robots = [allocation[st.id].robot for st in decomposition.subtasks
                  if st.object == obj and st.id in allocation]
        if robots and all(r in correct_robots(scenario, obj) for r in robots):
            correct += 1
    return exact, correct, exact and correct == len(task.objects)


def task_score(task: Task, planner: str, seeds: tuple[int, int], decomposition: Decomposition,
               allocation: Allocation, scenario: Scenario) -> TaskScore:
    """The full record of one planned task (what ``--json`` lists under ``tasks``)."""
    exact, correct, success = score_task(task, decomposition, allocation, scenario)
    return TaskScore(
        planner=planner, seed=seeds[0], task_seed=seeds[1], id=task.id, type=task.type,
        instruction=task.instruction, objects=task.objects,
        subtasks=[{"id": st.id, "object": st.object} for st in decomposition.subtasks],
        allocation={sid: {"robot": a.robot, "reason": a.reason} for sid, a in allocation.items()},
        decomposition_exact=exact, correct_subtasks=correct, success=success,
    )
