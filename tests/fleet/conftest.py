"""Fixtures: real fleets on loopback, every process killed however the test ends."""

from __future__ import annotations

import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

from fleetproc import LocalFleet, make_fleet


@pytest.fixture
def new_fleet(tmp_path: Path) -> Iterator[LocalFleet]:
    """An empty fleet (start the world and robots in the test); killed however the test ends."""
    fleet = make_fleet(tmp_path, "t" + tmp_path.name[-8:].replace("_", ""))
    try:
        yield fleet
    finally:
        fleet.stop()


@pytest.fixture(scope="session")
def demo_fleet(tmp_path_factory: pytest.TempPathFactory) -> Iterator[LocalFleet]:
    """The paper house's world and its two robots, live, shared by the session's tests.

    Tests that use it leave the robots running; ``fresh_world`` puts the objects back.
    """
    fleet = make_fleet(tmp_path_factory.mktemp("demo"), "demo")
    try:
        fleet.world()
        for robot in ("robot1", "robot2"):
            fleet.robot(robot)
        fleet.wait(["robot1", "robot2"])
        yield fleet
    finally:
        fleet.stop()


@pytest.fixture
def fresh_world(demo_fleet: LocalFleet) -> LocalFleet:
    """The shared demo fleet with every object back in its room, and its robots live (a test
    before may have restarted one, or the router: a reconnect takes seconds)."""
    demo_fleet.wait(["robot1", "robot2"])
    demo_fleet.reset_world()
    return demo_fleet
