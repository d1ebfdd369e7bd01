"""Fixtures for the benchmark tests: the arena (the house is shared) and the paper's tables."""

from __future__ import annotations

import pytest

from onsite.knowledge import KnowledgeSet
from onsite.knowledge_sets import resolve_knowledge
from onsite.scenario import Scenario, load_scenario


@pytest.fixture(scope="session")
def arena() -> Scenario:
    return load_scenario("robocup_arena")


@pytest.fixture(scope="session")
def tables(house: Scenario) -> KnowledgeSet:
    return resolve_knowledge("paper_tables", house)
