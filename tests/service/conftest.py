"""Fixtures: a real `onsite serve` on 127.0.0.1 with its own simulated fleet, shared by the tests."""

from __future__ import annotations

import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

from served import Served


@pytest.fixture(scope="session")
def service(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Served]:
    """A service at time scale 0.01 (the demo's 66 s take under a second), shared by the modules
    of the ``service`` group (one worker runs them)."""
    root = tmp_path_factory.mktemp("serve")
    served = Served(root, "s" + root.name.replace("_", "")[-10:], 0.01)
    try:
        yield served.start()
    finally:
        served.stop()


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """The service's tests run on one worker, sharing its server; the restart's (a server of its
    own) may run beside them."""
    for item in items:
        path = Path(str(item.fspath))
        if "service" in path.parts:
            item.add_marker(pytest.mark.xdist_group(path.stem if "restart" in path.stem else "service"))
