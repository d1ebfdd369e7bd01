"""Runs to replay: two robots on two floors, one with a halted robot, one on a shared gather room."""

from __future__ import annotations

import pytest

from onsite.execution.trace import Reallocation
from onsite.knowledge import KnowledgeSet
from onsite.knowledge_sets import paper_tables
from onsite.pipeline import RunResult, run_simulated
from onsite.planning.planners.registry import make_planner
from onsite.scenario import Scenario
from onsite.sim.faults import parse_faults
from onsite.viz import Replay, build_replay

APPLE_AND_BANANA = "Could you please find an apple and a banana?"


@pytest.fixture(scope="session")
def tables() -> KnowledgeSet:
    return paper_tables()


@pytest.fixture(scope="session")
def run(house: Scenario, tables: KnowledgeSet) -> RunResult:
    """Both robots deliver; robot1 fails two grasps on the way."""
    return run_simulated(APPLE_AND_BANANA, house, tables, make_planner("grounded"),
                         knowledge_name="paper_tables")


@pytest.fixture(scope="session")
def halted_run(house: Scenario, tables: KnowledgeSet) -> RunResult:
    """robot1 halts after its pick; a reallocation is added so the marks have one to draw."""
    faults = parse_faults(["robot1:halt-after-pick"], house)
    result = run_simulated(APPLE_AND_BANANA, house, tables, make_planner("grounded"),
                           knowledge_name="paper_tables", faults=faults)
    moved = Reallocation.model_validate({"subtask": "s1", "object": "apple", "from": "robot1",
                                         "to": "robot2", "time": result.robots["robot1"].end})
    return result.model_copy(update={"reallocations": [*result.reallocations, moved]})


@pytest.fixture(scope="session")
def replay(run: RunResult, house: Scenario, tables: KnowledgeSet) -> Replay:
    return build_replay(run, house.site, tables)


@pytest.fixture(scope="session")
def halted_replay(halted_run: RunResult, house: Scenario, tables: KnowledgeSet) -> Replay:
    return build_replay(halted_run, house.site, tables, "banana")
