"""Fixtures for the benchmark tests: the built-in scenarios and the paper's tables."""

from __future__ import annotations

import pytest

from onsite.knowledge import KnowledgeSet
from onsite.knowledge_sets import resolve_knowledge
from onsite.scenario import Scenario, load_scenario


@pytest.fixture(scope="session")
def house() -> Scenario:
    return load_scenario("paper_house")


@pytest.fixture(scope="session")
def arena() -> Scenario:
    return load_scenario("robocup_arena")


@pytest.fixture(scope="session")
def tables(house: Scenario) -> KnowledgeSet:
    return resolve_knowledge("paper_tables", house)
