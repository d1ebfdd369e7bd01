"""Each robot owns its knowledge: a robot given only its own knowledge file joins, and the
coordinator plans from what the robots report (never from a scenario, which it never reads)."""

from __future__ import annotations

from pathlib import Path

import pytest
from fleetcheck import DEMO
from fleetproc import LocalFleet

import onsite.scenario
from onsite.fleet.run.coordinator import Fleet, run_fleet
from onsite.fleet.wire.session import Endpoints
from onsite.knowledge import KnowledgeSet, RobotKnowledge, save_knowledge
from onsite.knowledge_sets import resolve_knowledge
from onsite.planning.planners.registry import make_planner
from onsite.scenario import load_scenario


def own_files(tmp: Path, knowledge: KnowledgeSet) -> dict[str, Path]:
    """One folder per robot, holding that robot's knowledge alone."""
    out = {}
    for robot, k in knowledge.items():
        save_knowledge({robot: k}, tmp / robot)
        out[robot] = tmp / robot / f"{robot}.json"
    return out


def run_with(fleet: LocalFleet, files: dict[str, Path], monkeypatch: pytest.MonkeyPatch):  # type: ignore[no-untyped-def]
    fleet.world()
    for robot, path in files.items():
        fleet.robot(robot, "--knowledge", str(path))
    fleet.wait(list(files))

    def no_truth(*_: object, **__: object) -> None:
        raise AssertionError("the coordinator read a scenario")

    monkeypatch.setattr(onsite.scenario, "load_scenario", no_truth)
    return run_fleet(DEMO, make_planner("grounded"), Fleet(
        endpoints=Endpoints(connect=(fleet.endpoint,)), name=fleet.name, wait=2))


def tables() -> KnowledgeSet:
    return resolve_knowledge("paper_tables", load_scenario("paper_house"))


def test_robots_given_only_their_own_knowledge_files_run_the_demo(
        new_fleet: LocalFleet, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    result = run_with(new_fleet, own_files(tmp_path, tables()), monkeypatch)
    assert result.success and result.delivered == ["apple", "banana"]
    assert result.allocation["s1"].robot == "robot1"  # robot1 reported the apple


def test_the_plan_follows_what_the_robots_report(
        new_fleet: LocalFleet, tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    ks = tables()
    r1, r2 = ks["robot1"], ks["robot2"]
    forgot = RobotKnowledge.model_validate({**r1.model_dump(), "objects": {
        o: v for o, v in r1.objects.items() if o != "apple"}})
    believes = RobotKnowledge.model_validate({**r2.model_dump(), "objects": {
        **r2.objects, "apple": r2.objects["banana"]}})
    result = run_with(new_fleet, own_files(tmp_path, {"robot1": forgot, "robot2": believes}),
                      monkeypatch)
    assert result.allocation["s1"].robot == "robot2"  # robot2 now reports the apple
    assert "apple" in result.undelivered  # and it is not on robot2's floor
