"""Fixtures: a real `onsite serve` on 127.0.0.1 with its own simulated fleet, shared by a module."""

from __future__ import annotations

import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

from served import Served


@pytest.fixture(scope="module")
def service(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Served]:
    """A service at time scale 0.01 (the demo's 66 s take under a second)."""
    root = tmp_path_factory.mktemp("serve")
    served = Served(root, "s" + root.name.replace("_", "")[-10:], 0.01)
    try:
        yield served.start()
    finally:
        served.stop()
