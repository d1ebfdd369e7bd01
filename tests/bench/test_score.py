"""Scoring and summaries: the paper's success criterion, accuracy, exact match, 95% CIs."""

from __future__ import annotations

import math

import pytest

from onsite.bench.score import score_task
from onsite.bench.summary import mean_ci
from onsite.bench.tasks import Task
from onsite.planning.types import Assignment, Decomposition, DecompositionStatus, make_subtasks
from onsite.scenario import Scenario

TASK = Task(id="m", type="mixed", instruction="find the apple and the cup", objects=["apple", "cup"])


def _plan(objects: list[str], robots: list[str]) -> tuple[Decomposition, dict[str, Assignment]]:
    subtasks = make_subtasks(objects)
    alloc = {st.id: Assignment(robot=r, reason="test") for st, r in zip(subtasks, robots, strict=True)}
    return Decomposition(subtasks=subtasks, status=DecompositionStatus.OK), alloc


@pytest.mark.parametrize(("objects", "robots", "expected"), [
    (["apple", "cup"], ["robot1", "robot2"], (True, 2, True)),
    (["cup", "apple"], ["robot2", "robot1"], (True, 2, True)),
    (["apple", "cup"], ["robot2", "robot2"], (True, 1, False)),
    (["apple"], ["robot1"], (False, 1, False)),
    (["apple", "cup", "banana"], ["robot1", "robot2", "robot2"], (False, 2, False)),
    (["apple", "apple", "cup"], ["robot1", "robot1", "robot2"], (False, 2, False)),
])
def test_success_needs_exact_objects_and_right_robots(
        house: Scenario, objects: list[str], robots: list[str], expected: tuple[bool, int, bool]) -> None:
    decomposition, allocation = _plan(objects, robots)
    assert score_task(TASK, decomposition, allocation, house) == expected


def test_an_unallocated_target_is_wrong(house: Scenario) -> None:
    decomposition, allocation = _plan(["apple", "cup"], ["robot1", "robot2"])
    del allocation["s2"]
    assert score_task(TASK, decomposition, allocation, house) == (True, 1, False)


def test_mean_ci() -> None:
    mean, half = mean_ci([10.0, 12.0, 14.0])
    assert mean == 12.0 and half == pytest.approx(4.968, abs=1e-3)  # t(0.975, 2) * 2 / sqrt(3)
    assert mean_ci([5.0]) == (5.0, None)
    assert math.isnan(mean_ci([])[0])
