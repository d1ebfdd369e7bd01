"""`onsite fleet up` gives each robot process its own knowledge: ROBOT=FILE, or its part of a
file holding several robots; a robot's own file holding another robot's knowledge is refused."""

from __future__ import annotations

import asyncio
import contextlib
import os
import signal
import subprocess
import sys
from pathlib import Path

import pytest
from fleetproc import free_port

from onsite.errors import UsageError
from onsite.fleet.manage.knowledge_parts import knowledge_parts, split_specs
from onsite.fleet.manage.state_file import FleetState
from onsite.fleet.wire.discovery import wait_for_robots
from onsite.fleet.wire.protocol import robot_key
from onsite.fleet.wire.session import Bridge, Endpoints, close_session, open_session
from onsite.knowledge import KnowledgeSet, RobotKnowledge, load_knowledge_path, save_knowledge
from onsite.knowledge_sets import resolve_knowledge
from onsite.scenario import load_scenario

ROBOTS = ["robot1", "robot2"]


def onsite(env: dict[str, str], *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "onsite", *args], capture_output=True, text=True,
                          env=env, timeout=180)


def tables() -> KnowledgeSet:
    """The paper's tables, robot1's without the banana (so its own file is told apart)."""
    ks = resolve_knowledge("paper_tables", load_scenario("paper_house"))
    r1 = ks["robot1"]
    trimmed = {o: v for o, v in r1.objects.items() if o != "banana"}
    return {**ks, "robot1": r1.model_copy(update={"objects": trimmed})}


def own_files(tmp: Path, ks: KnowledgeSet) -> dict[str, Path]:
    for robot, k in ks.items():
        save_knowledge({robot: k}, tmp / robot)
    return {r: tmp / r / f"{r}.json" for r in ks}


async def reported(endpoint: str, fleet: str) -> dict[str, RobotKnowledge]:
    session = open_session(Endpoints(connect=(endpoint,)))
    bridge = Bridge(session, asyncio.get_running_loop())
    try:
        await wait_for_robots(bridge, fleet, ROBOTS, timeout=60)
        return {r: RobotKnowledge.model_validate_json(
            (await bridge.get(robot_key(fleet, r, "knowledge")))[0][1]) for r in ROBOTS}
    finally:
        close_session(session)


def up_and_ask(tmp: Path, fleet: str, *knowledge: str) -> tuple[FleetState, dict[str, RobotKnowledge]]:
    """Start the fleet with these ``--knowledge`` values, ask each robot, stop it."""
    env = {**os.environ, "ONSITE_CACHE_DIR": str(tmp / "cache")}
    endpoint = f"tcp/127.0.0.1:{free_port()}"
    state_file = tmp / "cache" / "fleet" / f"{fleet}.json"
    args = [a for k in knowledge for a in ("--knowledge", k)]
    try:
        up = onsite(env, "fleet", "up", "--fleet-name", fleet, "--endpoint", endpoint,
                    "--time-scale", "0.01", *args)
        assert up.returncode == 0, up.stderr + up.stdout
        state = FleetState.model_validate_json(state_file.read_text())
        return state, asyncio.run(reported(endpoint, fleet))
    finally:
        if state_file.exists():
            onsite(env, "fleet", "down", "--fleet-name", fleet)
        if state_file.exists():
            for p in FleetState.model_validate_json(state_file.read_text()).processes:
                with contextlib.suppress(ProcessLookupError):
                    os.kill(p.pid, signal.SIGKILL)


def knowledge_arg(state: FleetState, robot: str) -> str:
    argv = next(p.argv for p in state.processes if p.role == robot)
    return argv[argv.index("--knowledge") + 1]


def test_each_robot_is_given_its_own_file(tmp_path: Path) -> None:
    ks = tables()
    files = own_files(tmp_path / "own", ks)
    state, answers = up_and_ask(tmp_path, "ownfiles", *(f"{r}={p}" for r, p in files.items()))
    assert answers == ks  # robot1 reports its own trimmed table, robot2 its own
    assert {r: knowledge_arg(state, r) for r in ROBOTS} == {r: str(p) for r, p in files.items()}


def test_a_file_of_every_robot_is_split_into_each_robots_own_part(tmp_path: Path) -> None:
    ks = tables()
    save_knowledge(ks, tmp_path / "all")
    state, answers = up_and_ask(tmp_path, "split", str(tmp_path / "all"))
    assert answers == ks
    for r in ROBOTS:  # the file a robot process read holds its part alone
        assert load_knowledge_path(Path(knowledge_arg(state, r))) == {r: ks[r]}


def test_a_robots_own_file_holding_another_robots_knowledge_is_refused(tmp_path: Path) -> None:
    files = own_files(tmp_path / "own", tables())
    env = {**os.environ, "ONSITE_CACHE_DIR": str(tmp_path / "cache")}
    up = onsite(env, "fleet", "up", "--fleet-name", "wrong", "--endpoint",
                f"tcp/127.0.0.1:{free_port()}", "--knowledge", f"robot1={files['robot2']}",
                "--knowledge", f"robot2={files['robot2']}")
    assert up.returncode != 0
    lines = [line for line in up.stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and "holds the knowledge of robot2" in lines[0], up.stderr
    assert "--knowledge" in lines[0]
    assert not (tmp_path / "cache" / "fleet" / "wrong.json").exists()  # nothing was started


def test_the_knowledge_values_are_checked_before_anything_starts(tmp_path: Path) -> None:
    files = own_files(tmp_path, tables())
    assert split_specs(["paper_tables", f"robot1={files['robot1']}"], ROBOTS, "learned") == (
        "paper_tables", {"robot1": files["robot1"]})
    assert split_specs([], ROBOTS, "learned") == ("learned", {})
    for specs, why in ((["paper_tables", "learned"], "give one knowledge set"),
                       ([f"robot9={files['robot1']}"], "robot9 is not a robot of this fleet"),
                       ([f"robot1={files['robot1']}"] * 2, "given its own file twice")):
        with pytest.raises(UsageError, match=why):
            split_specs(specs, ROBOTS, "learned")
    parts = knowledge_parts([f"robot1={files['robot1']}"], ROBOTS, tmp_path / "out", "paper_tables")
    assert parts == {"robot1": str(files["robot1"]), "robot2": "paper_tables"}
    with pytest.raises(UsageError, match="no such knowledge file"):
        knowledge_parts([f"robot1={tmp_path / 'nowhere.json'}"], ["robot1"], tmp_path, "learned")
    save_knowledge({"robot1": tables()["robot1"]}, tmp_path / "one")
    with pytest.raises(UsageError, match="no entry for robot2"):
        knowledge_parts([str(tmp_path / "one")], ROBOTS, tmp_path / "out", "learned")
