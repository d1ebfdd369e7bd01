"""Fixtures: a ROS 2 domain of the tests' own on loopback and simulated ROS 2 robots in it.

Every ROS 2 process runs apart from the test process (``ros2proc``); simulated robots live for
one module and leave the graph cleanly (SIGTERM).
"""

from __future__ import annotations

import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))
sys.path.insert(0, str(Path(__file__).parent.parent / "fleet"))
sys.path.insert(0, str(Path(__file__).parent.parent / "ros"))

from ros2proc import Ros2Domain, domain_of


@pytest.fixture(scope="session", autouse=True)
def ros2_interfaces(tmp_path_factory: pytest.TempPathFactory) -> None:
    """The interfaces built into this environment once (``onsite ros2 setup``; a second is up to
    date in a fraction of a second), so the README's ``pytest`` works on a fresh install too;
    the workers take turns under one lock."""
    import fcntl
    import subprocess

    lock = tmp_path_factory.getbasetemp().parent / "ros2-setup.lock"
    with lock.open("w") as held:
        fcntl.flock(held, fcntl.LOCK_EX)
        done = subprocess.run([sys.executable, "-m", "onsite", "ros2", "setup"], capture_output=True,
                              text=True, timeout=900)
    assert done.returncode == 0, done.stderr


@pytest.fixture(scope="module")
def ros2(tmp_path_factory: pytest.TempPathFactory, worker_id: str) -> Iterator[Ros2Domain]:
    """A domain for the module's processes (each worker its own), killed when it ends."""
    domain = Ros2Domain(tmp_path_factory.mktemp("ros2"), domain_of(worker_id))
    try:
        yield domain
    finally:
        domain.stop()


@pytest.fixture(scope="module")
def sure_house(ros2: Ros2Domain) -> Path:
    """The paper house with skills that never fail by chance (outcomes follow from the state)."""
    import onsite

    text = (Path(onsite.__file__).parent / "scenarios" / "paper_house.yaml").read_text(encoding="utf-8")
    line = next(x for x in text.splitlines() if x.strip().startswith("failure:"))
    path: Path = ros2.logs / "sure_house.yaml"
    path.write_text(text.replace(line, "  failure: {}"), encoding="utf-8")
    return path
