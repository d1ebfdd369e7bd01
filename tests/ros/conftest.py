"""Fixtures: a roscore of the tests' own on a free port and simulated ROS robots against it.

The test process's own ROS node belongs to the session's master (rospy gives a process one node,
on one master), so a test that needs another master (to kill it) runs its client in a subprocess.
Simulated ROS robots live for one module or one test and leave the master cleanly (SIGTERM).
"""

from __future__ import annotations

import os
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))
sys.path.insert(0, str(Path(__file__).parent.parent / "fleet"))

from rosproc import ROSCORE, RosMaster, end, ros_env, wait_for_file

FAST, SLOW = 0.01, 0.2
"""Time scales of the two simulated robots: robot1 drives in tenths of a second, robot2 in
seconds (long enough to preempt)."""


@pytest.fixture(scope="session")
def master(tmp_path_factory: pytest.TempPathFactory) -> Iterator[RosMaster]:
    """The session's ROS master; this process's environment points at it."""
    if ROSCORE is None:
        pytest.skip("ROS 1 is not installed (apt-get install ros-core python3-rospy "
                    "python3-actionlib python3-move-base-msgs)")
    ros = RosMaster(tmp_path_factory.mktemp("ros")).up()
    os.environ.update(ros_env(ros.port))
    try:
        yield ros
    finally:
        ros.stop()


@pytest.fixture(scope="module")
def sure_house(master: RosMaster) -> Path:
    """The paper house with skills that never fail by chance (outcomes follow from the state)."""
    import onsite

    text = (Path(onsite.__file__).parent / "scenarios" / "paper_house.yaml").read_text(encoding="utf-8")
    line = next(x for x in text.splitlines() if x.strip().startswith("failure:"))
    path: Path = master.logs / "sure_house.yaml"  # one name: every module writes the same text
    path.write_text(text.replace(line, "  failure: {}"), encoding="utf-8")
    return path


@pytest.fixture(scope="module")
def sim_configs(master: RosMaster, sure_house: Path) -> Iterator[dict[str, Path]]:
    """robot1 and robot2 of the sure house as simulated ROS robots (for one module: they leave
    the master when it ends); their config files."""
    configs = {r: master.logs / f"{r}.yaml" for r in ("robot1", "robot2")}
    procs = {r: master.sim_robot(r, FAST if r == "robot1" else SLOW, configs[r], "--scenario",
                                 str(sure_house)) for r in configs}
    try:
        for robot, proc in procs.items():
            wait_for_file(configs[robot], proc)
        yield configs
    finally:
        end(list(procs.values()))
