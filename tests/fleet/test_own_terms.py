"""A robot on its own terms: served with no scenario, its taught places are the site, and the
run delivers to a taught place named in the request or given with ``--deliver-to``."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from collections.abc import Iterator
from pathlib import Path

import pytest
from fleetproc import LocalFleet, make_fleet

from onsite.errors import UsageError
from onsite.fleet.robot.own_site import own_part
from onsite.knowledge import ObjectPresence, Place, RobotKnowledge, save_knowledge
from onsite.runs.delivery import delivery_site
from onsite.scenario import load_scenario
from onsite.site import Site

HERE = Path(__file__).parent
ROBOT = "rover"


def taught() -> RobotKnowledge:
    """What a robot taught by voice knows: its places by the words it heard, one object."""
    def place(name: str, x: float, y: float, *others: str) -> Place:
        return Place(id=name, name=name, words={name: 0.8, **{w: 0.2 for w in others}},
                     mean=[x, y], covariance=[[0.25, 0.0], [0.0, 1.0]])

    places = [place("office", 0.0, 0.0, "study"), place("living", 6.0, 0.0, "lounge"),
              place("kitchen", 6.0, 5.0)]
    apple = ObjectPresence(marginal=0.9, presence={"office": 0.2, "living": 0.2, "kitchen": 0.6})
    return RobotKnowledge(robot=ROBOT, places=places, objects={"apple": apple})


def test_a_robots_knowledge_is_its_part_of_the_site() -> None:
    part = own_part(ROBOT, taught(), capacity=2)
    assert [r.id for r in part.rooms] == ["office", "living", "kitchen"]
    assert part.zone.id == ROBOT and part.zone.gather == "" and part.spec.capacity == 2
    assert len(part.zone.doors) == 3  # no map: every two places joined
    office = part.rooms[0]
    assert office.words == ["study"] and office.rect == (-1.0, -2.0, 1.0, 2.0)  # mean +- 2 sd
    assert part.labels == {"apple": []}
    with pytest.raises(UsageError, match="'garage' is not one of its places"):
        own_part(ROBOT, taught(), deliver_to="garage")
    assert own_part(ROBOT, taught(), deliver_to="kitchen").spec.start == "kitchen"


def test_places_known_by_name_alone_take_the_poses_the_robots_own_config_gives() -> None:
    from onsite.core.skills import Pose
    from onsite.fleet.robot.robot_process import posed_by_config

    named = [Place(id=n, name=n, words={n: 1.0}) for n in ("office", "living", "kitchen")]
    knowledge = RobotKnowledge(robot=ROBOT, places=named, objects={})
    with pytest.raises(UsageError, match="place 'office' has no position"):
        own_part(ROBOT, knowledge)
    posed = posed_by_config(knowledge, {"office": Pose(x=1.0, y=2.0), "kitchen": Pose(x=6.0, y=5.0),
                                        "garage": Pose(x=9.0, y=9.0)})
    with pytest.raises(UsageError, match="place 'living' has no position"):  # not in the config
        own_part(ROBOT, posed)
    posed = posed_by_config(knowledge, {"office": Pose(x=1.0, y=2.0), "living": Pose(x=6.0, y=0.0),
                                        "kitchen": Pose(x=6.0, y=5.0)})
    rooms = {r.id: r for r in own_part(ROBOT, posed).rooms}
    assert rooms["office"].pose is not None and (rooms["office"].pose.x, rooms["office"].pose.y) == (1.0, 2.0)
    learned = posed_by_config(taught(), {"office": Pose(x=50.0, y=50.0)})
    assert learned.places[0].pose == taught().places[0].pose  # a learned position is kept


def _own_site() -> Site:
    part = own_part(ROBOT, taught())
    return Site(name=part.site, rooms={r.id: r for r in part.rooms}, zones={ROBOT: part.zone},
                robots={ROBOT: part.spec}, labels=part.labels)


@pytest.mark.parametrize(("instruction", "to", "gather"), [
    ("Bring an apple to the office", None, "office"),
    ("Put the apple in the living room", None, "living"),
    ("Bring an apple into my lounge", None, "living"),   # a taught word of the place
    ("Find an apple", "kitchen", "kitchen"),
    ("Bring an apple to the office", "kitchen", "kitchen"),  # as given, over the request
])
def test_the_delivery_place_is_the_runs_to_say(instruction: str, to: str | None, gather: str) -> None:
    assert delivery_site(_own_site(), instruction, to).zones[ROBOT].gather == gather


def test_a_run_with_nowhere_to_deliver_is_refused_naming_both_ways() -> None:
    with pytest.raises(UsageError, match=r"where should rover bring.*deliver_to.*in the request"):
        delivery_site(_own_site(), "Find an apple in the office")
    with pytest.raises(UsageError, match="no robot knows a place 'garage'"):
        delivery_site(_own_site(), "Find an apple", "garage")
    house = load_scenario("paper_house").site
    with pytest.raises(UsageError, match="names every area's delivery place already"):
        delivery_site(house, "Find an apple", "kitchen")
    assert delivery_site(house, "Bring an apple to the kitchen") == house


SITE = """\
name: rover's flat
zones:
  - id: flat
    gather: living
    doors: [[office, living], [living, kitchen]]
    rooms:
      - {id: office, rect: [-1, -2, 1, 2]}
      - {id: living, rect: [5, -1, 7, 1], words: [lounge]}
      - {id: kitchen, rect: [5, 4, 7, 6]}
robots:
  - {id: rover, zone: flat, start: office}
labels:
  apple: [ringo]
"""


def test_a_site_file_is_a_scenario_without_the_truth(tmp_path: Path,
                                                     capsys: pytest.CaptureFixture[str]) -> None:
    from helpers import cli_one_line_error
    from onsite.site_file import load_site

    path = tmp_path / "site.yaml"
    path.write_text(SITE)
    site = load_site(path)
    assert site.zones["flat"].gather == "living" and site.labels == {"apple": ["ringo"]}
    path.write_text(SITE + "objects: [{id: apple, room: kitchen}]\n")
    with pytest.raises(UsageError, match="a site file says nothing of where objects are"):
        load_site(path)
    path.write_text(SITE.replace("start: office", "start: garage"))
    with pytest.raises(UsageError, match=r"robots\.rover\.start: 'garage' is not a room of zone flat"):
        load_site(path)
    path.write_text(SITE.replace("office", "study"))  # the robot was taught "office"
    knowledge = save_knowledge({ROBOT: taught()}, tmp_path / "knowledge")[0]
    line = cli_one_line_error(capsys, "robot", "serve", "--robot", ROBOT, "--site", str(path),
                              "--knowledge", str(knowledge), "--backend", "toy_robots:TaughtRobot")
    assert "places.0.name 'office' is not a room of its zone flat" in line


@pytest.fixture(params=["own", "site"])
def own_robot(request: pytest.FixtureRequest, tmp_path: Path) -> Iterator[LocalFleet]:
    """One robot process, its own hub, with no scenario: a third-party backend and the
    knowledge it was taught; with no site either, or with a site file of its home."""
    fleet = make_fleet(tmp_path, "own" + tmp_path.name[-6:].replace("_", ""))
    fleet.env["PYTHONPATH"] = os.pathsep.join([str(HERE), fleet.env.get("PYTHONPATH", "")])
    knowledge = save_knowledge({ROBOT: taught()}, tmp_path / "knowledge")[0]
    site = tmp_path / "site.yaml"
    site.write_text(SITE)
    fleet.start(ROBOT, "robot", "serve", "--robot", ROBOT, "--fleet-name", fleet.name, "--listen",
                fleet.endpoint, "--knowledge", str(knowledge), "--backend", "toy_robots:TaughtRobot",
                *(["--site", str(site)] if request.param == "site" else []))
    try:
        yield fleet
    finally:
        fleet.stop()


def _run(fleet: LocalFleet, *args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "onsite", "run", *args, "--fleet", "--connect",
                           fleet.endpoint, "--fleet-name", fleet.name, "--wait-robots", ROBOT,
                           "--model", "scripted", "--planner", "grounded", "--json"],
                          capture_output=True, text=True, env=fleet.env, timeout=120)


def test_a_robot_with_no_scenario_fetches_to_its_taught_place(own_robot: LocalFleet,
                                                             request: pytest.FixtureRequest) -> None:
    with_site = request.node.callspec.params["own_robot"] == "site"
    if with_site:  # the site names the delivery room
        out = _run(own_robot, "Could you please find an apple?")
        assert out.returncode == 0, out.stderr
        steps = [(s["skill"], s["argument"]) for s in json.loads(out.stdout)["robots"][ROBOT]["steps"]]
        assert steps[-2:] == [("navigation", "living"), ("place", "living")]
        return
    refused = _run(own_robot, "Could you please find an apple?")
    assert refused.returncode == 2, refused.stderr
    assert refused.stderr.count("\n") == 1 and "--deliver-to" in refused.stderr
    out = _run(own_robot, "Could you please bring an apple to the office?")
    assert out.returncode == 0, out.stderr
    result = json.loads(out.stdout)
    steps = [(s["skill"], s["argument"]) for s in result["robots"][ROBOT]["steps"]]
    assert ("navigation", "kitchen") in steps and ("pick", "apple") in steps
    assert steps[-2:] == [("navigation", "office"), ("place", "office")]
    assert result["success"]
    status = subprocess.run([sys.executable, "-m", "onsite", "fleet", "status", "--fleet-name",
                             own_robot.name, "--connect", own_robot.endpoint, "--json"],
                            capture_output=True, text=True, env=own_robot.env, timeout=60, check=True)
    row = json.loads(status.stdout)[0]  # its backend says nowhere: where its last drive ended
    assert row["robot"] == ROBOT and row["room"] == "office" and row["places"][0] == "office"
