"""Fixtures for the spatial concept tests: the house's sessions and the knowledge learned from them."""

from __future__ import annotations

from pathlib import Path

import pytest

from onsite.knowledge import RobotKnowledge
from onsite.scenario import Scenario
from onsite.spatial_concepts import Observation, generate_sessions, learn_scenario


@pytest.fixture(autouse=True)
def _private_cache(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    """Every test gets an empty cache folder of its own."""
    monkeypatch.setenv("ONSITE_CACHE_DIR", str(tmp_path / "cache"))


@pytest.fixture(scope="session")
def robot1_sessions(house: Scenario) -> list[Observation]:
    return generate_sessions(house, "robot1", seed=0)


@pytest.fixture(scope="session")
def learned_by_seed(house: Scenario) -> dict[int, dict[str, RobotKnowledge]]:
    """The paper's set-up learned on three seeds (no cache)."""
    return {seed: learn_scenario(house, seed=seed) for seed in (0, 1, 2)}
