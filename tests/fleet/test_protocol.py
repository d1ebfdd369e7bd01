"""The fleet's keys, safe Zenoh configuration, the site robots report, objects lost in transit."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from onsite.cli.fleet import parse_wanted
from onsite.errors import UsageError
from onsite.fleet.robot.own_site import scenario_part
from onsite.fleet.robot.robot_process import RobotOptions, robot_info
from onsite.fleet.run.report import mark_lost_in_transit
from onsite.fleet.wire.discovery import fleet_knowledge, fleet_site
from onsite.fleet.wire.protocol import RobotInfo, robot_key, robot_of, world_key
from onsite.fleet.wire.session import Endpoints, check_endpoint, check_name, zenoh_config
from onsite.knowledge_sets import resolve_knowledge
from onsite.pipeline import run_simulated
from onsite.planning.planners.registry import make_planner
from onsite.runs.runner import carried
from onsite.scenario import load_scenario
from onsite.sim.faults import Fault


def test_every_key_is_under_the_fleet_name() -> None:
    assert robot_key("home", "robot1", "execute") == "onsite/home/robot/robot1/execute"
    assert world_key("home", "act") == "onsite/home/world/act"
    assert robot_of("onsite/home/robot/robot7/alive") == "robot7"
    assert robot_of(world_key("home", "alive")) == ""


@pytest.mark.parametrize("bad", ["a/b", "robot*", "", "x y", "$x"])
def test_names_that_are_not_one_key_chunk_are_refused(bad: str) -> None:
    with pytest.raises(UsageError, match="letters, digits"):
        check_name(bad, "fleet name")


def test_bad_endpoints_say_the_form_to_use() -> None:
    assert check_endpoint("tcp/127.0.0.1:7447") == "tcp/127.0.0.1:7447"
    with pytest.raises(UsageError, match="PROTOCOL/HOST:PORT"):
        check_endpoint("127.0.0.1")


def test_default_config_stays_on_loopback_without_multicast() -> None:
    client = zenoh_config(Endpoints(connect=("tcp/127.0.0.1:7447",)))
    assert json.loads(client.get_json("scouting/multicast/enabled")) is False
    assert json.loads(client.get_json("mode")) == "client"
    assert json.loads(client.get_json("connect/endpoints")) == ["tcp/127.0.0.1:7447"]
    assert json.loads(client.get_json("listen/endpoints")) == []
    hub = zenoh_config(Endpoints(listen=("tcp/127.0.0.1:7450",)))
    assert json.loads(hub.get_json("mode")) == "router"
    assert json.loads(hub.get_json("listen/endpoints")) == ["tcp/127.0.0.1:7450"]
    assert json.loads(hub.get_json("scouting/multicast/enabled")) is False


def test_a_users_zenoh_config_file_is_passed_through(tmp_path: Path) -> None:
    path = tmp_path / "zenoh.json5"
    path.write_text('{ mode: "peer", scouting: { multicast: { enabled: false } }, '
                    'connect: { endpoints: ["tcp/127.0.0.1:9000"] }, queries_default_timeout: 1234 }')
    conf = zenoh_config(Endpoints(config_file=path))
    assert json.loads(conf.get_json("mode")) == "peer"
    assert json.loads(conf.get_json("queries_default_timeout")) == 1234
    assert json.loads(conf.get_json("connect/endpoints")) == ["tcp/127.0.0.1:9000"]
    with pytest.raises(UsageError, match="no such file"):
        zenoh_config(Endpoints(config_file=tmp_path / "missing.json5"))


def test_wait_robots_takes_a_count_or_ids() -> None:
    assert parse_wanted("3") == 3 and parse_wanted(None) is None
    assert parse_wanted("robot1, robot2") == ["robot1", "robot2"]
    for bad in ("0", " , "):
        with pytest.raises(UsageError, match="--wait-robots"):
            parse_wanted(bad)


def test_the_site_the_robots_report_is_the_scenarios_site() -> None:
    sc = load_scenario("paper_house")
    ks = resolve_knowledge("paper_tables", sc)
    opts = RobotOptions(robot="robot1", scenario="paper_house", endpoints=Endpoints())
    reports = {r: (robot_info(scenario_part(sc.site, r), ks[r], opts, {}), ks[r]) for r in sc.robots}
    site = fleet_site(reports)
    assert site.robots == sc.site.robots and site.zones == sc.site.zones
    assert site.rooms == sc.site.rooms and site.labels == sc.site.labels
    assert fleet_knowledge(reports) == ks
    info = reports["robot1"][0]
    assert RobotInfo.model_validate_json(info.model_dump_json()) == info
    assert info.places == ks["robot1"].place_names() and info.zone.gather == "entrance"


def test_an_object_a_halted_robot_carried_is_reported_lost_in_transit() -> None:
    sc = load_scenario("paper_house")
    result = run_simulated("Could you please find an apple and a banana?", sc,
                           resolve_knowledge("paper_tables", sc), make_planner("grounded"),
                           faults=[Fault("robot1", "halt-after-pick")])
    assert carried(result.robots["robot1"]) == "apple" and carried(result.robots["robot2"]) is None
    marked = mark_lost_in_transit(result)
    assert any(n.startswith("apple: lost in transit (held by robot1): robot1 halted") for n in marked.notes)
    apple = next(r for r in marked.results if r.object == "apple")
    assert "lost in transit" in (apple.reason or "") and "apple" not in marked.delivered
    healthy = run_simulated("Could you please find an apple and a banana?", sc,
                            resolve_knowledge("paper_tables", sc), make_planner("grounded"))
    assert mark_lost_in_transit(healthy) == healthy


def test_nothing_listening_is_a_usage_error_that_says_what_to_start() -> None:
    from fleetproc import free_port

    from onsite.fleet.wire.session import open_session

    with pytest.raises(UsageError, match=r"start the fleet \(onsite fleet up\)") as err:
        open_session(Endpoints(connect=(f"tcp/127.0.0.1:{free_port()}",)))
    assert " at /" not in str(err.value)  # no source locations from Zenoh's message
