"""Test-wide settings (caches go to a temporary folder, never the user's) and shared fixtures."""

from __future__ import annotations

import os
import sys
from pathlib import Path

import pytest

from onsite.scenario import Scenario, load_scenario

sys.path.insert(0, str(Path(__file__).parent))


def pytest_xdist_auto_num_workers(config: pytest.Config) -> int:
    """``-n auto``: two workers more than the cores, as the suite waits on real robot processes,
    routers and servers more than it computes (on 2 cores, 4 workers: 6 min 22 s using 1.7
    cores, against 6 min 41 s with 3 workers and 7.3 min with 2)."""
    return (os.cpu_count() or 1) + 2


@pytest.fixture(scope="session")
def house() -> Scenario:
    """The paper's house, the built-in scenario (frozen, so one for the whole session)."""
    return load_scenario("paper_house")


@pytest.fixture(autouse=True)
def _isolated_cache(tmp_path_factory: pytest.TempPathFactory, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("ONSITE_CACHE_DIR", str(tmp_path_factory.getbasetemp() / "cache"))


@pytest.fixture(autouse=True)
def _embedded_model_only_when_slow(request: pytest.FixtureRequest,
                                   monkeypatch: pytest.MonkeyPatch) -> None:
    """Tests not marked ``slow`` run as on a machine without the embedded weights."""
    if request.node.get_closest_marker("slow") is None:
        monkeypatch.setenv("ONSITE_EMBEDDED", "off")


FLEET_SECOND = frozenset({"test_secure_fleet", "test_signals", "test_netns", "test_direct_links",
                          "test_interrupt_resume", "test_fleet_ros2"})
"""The fleet test files that run in the second fleet group: about half of the fleet tests' time,
so two workers start real robot processes at once, one test each, beside the CPU-bound ones."""


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Under pytest-xdist, the tests that start real robot processes (and their timing-based
    fault checks) run one after another in two groups, each on one worker, beside the CPU-bound
    ones; the ROS tests, which share one roscore, in one group."""
    for item in items:
        path = Path(str(item.fspath))
        if "fleet" in path.parts or "fleet" in path.stem:
            second = path.stem in FLEET_SECOND
            item.add_marker(pytest.mark.xdist_group("fleet2" if second else "fleet"))
        elif "ros" in path.parts:  # a roscore and simulated ROS robots
            item.add_marker(pytest.mark.xdist_group("ros"))
