"""A robot process that learned its own knowledge answers for it; fleet names keep fleets apart."""

from __future__ import annotations

import asyncio
from pathlib import Path

from fleetproc import LocalFleet

from onsite.fleet.wire.discovery import live_robots, wait_for_robots
from onsite.fleet.wire.protocol import robot_key
from onsite.fleet.wire.session import Bridge, Endpoints, close_session, open_session
from onsite.knowledge import RobotKnowledge
from onsite.scenario import load_scenario
from onsite.spatial_concepts import generate_sessions, learn_robot, read_observations, write_observations


async def ask_knowledge(endpoint: str, fleet: str, robot: str) -> tuple[RobotKnowledge, list[str], list[str]]:
    session = open_session(Endpoints(connect=(endpoint,)))
    bridge = Bridge(session, asyncio.get_running_loop())
    try:
        await wait_for_robots(bridge, fleet, [robot], timeout=60)
        replies = await bridge.get(robot_key(fleet, robot, "knowledge"))
        return (RobotKnowledge.model_validate_json(replies[0][1]), await live_robots(bridge, fleet),
                await live_robots(bridge, "demo"))
    finally:
        close_session(session)


def test_knowledge_query_answered_from_the_robots_own_observation_log(
        demo_fleet: LocalFleet, tmp_path: Path) -> None:
    log = tmp_path / "robot1.jsonl"
    write_observations(generate_sessions(load_scenario("paper_house"), "robot1", seed=3, visits=4), log)
    demo_fleet.start("robot1", "robot", "serve", "--robot", "robot1", "--fleet-name", "learner",
                     "--connect", demo_fleet.endpoint, "--observations", str(log), "--seed", "5")
    answered, learner, demo = asyncio.run(ask_knowledge(demo_fleet.endpoint, "learner", "robot1"))
    rooms = load_scenario("paper_house").zone_of("robot1").rooms  # its places named by its rooms
    assert answered == learn_robot("robot1", read_observations(log), seed=5, place_words=rooms)
    assert answered.objects  # it learned something from its log
    assert learner == ["robot1"] and demo == ["robot1", "robot2"]  # one hub, two fleets apart
