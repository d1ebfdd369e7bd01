"""The world applies a skill's effect when it completes, each call id at most once, and only
for the robot's live incarnation; a knowledge file holding one robot's part is enough."""

from __future__ import annotations

from pathlib import Path

import pytest

from onsite.core.skills import Skill, SkillCall
from onsite.errors import UsageError
from onsite.fleet.robot.own_knowledge import own_knowledge
from onsite.fleet.wire.protocol import ActRequest, incarnation_of, new_call_id, new_incarnation
from onsite.fleet.world.world_process import World
from onsite.knowledge import save_knowledge
from onsite.knowledge_sets import resolve_knowledge
from onsite.scenario import load_scenario

WALK = [SkillCall(skill=Skill.NAVIGATION, argument="kitchen"),
        SkillCall(skill=Skill.OBJECT_DETECTION, argument="apple")]
PICK = SkillCall(skill=Skill.PICK, argument="apple")


def act(world: World, call: SkillCall, cid: str, phase: str = "begin", inc: str = "i1") -> bool:
    reply = world.act(ActRequest(robot="robot1", call=call, id=cid, incarnation=inc, phase=phase))
    return reply.outcome.ok


def walk_to_the_apple(world: World) -> None:
    world.join("robot1", "i1")
    for call in WALK:
        cid = new_call_id()
        assert act(world, call, cid) and act(world, call, cid, "complete")


def lucky_pick(world: World) -> str:
    """A pick begun until the seeded grasp succeeds (a failed grasp is retried, as a robot would)."""
    for _ in range(20):
        cid = new_call_id()
        if act(world, PICK, cid):
            return cid
        act(world, PICK, cid, "complete")
    raise AssertionError("no grasp succeeded in 20 tries")


def test_a_pick_applies_only_when_it_completes_and_only_once() -> None:
    world = World(load_scenario("paper_house"))
    walk_to_the_apple(world)
    cid = lucky_pick(world)
    assert world.state().location["apple"] == "kitchen"  # begun: nothing applied yet
    assert act(world, PICK, cid)  # the same id again: answered, not re-run
    assert act(world, PICK, cid, "complete")
    assert world.state().location["apple"] == "carried by robot1"
    applied = world.state().applied["robot1"]
    assert act(world, PICK, cid, "complete") and act(world, PICK, cid)  # answered from the record
    assert world.state().applied["robot1"] == applied
    assert world.state().bodies["robot1"].held == ["apple"]


def test_an_aborted_pick_leaves_the_object_where_it_was() -> None:
    world = World(load_scenario("paper_house"))
    walk_to_the_apple(world)
    cid = lucky_pick(world)
    assert not act(world, PICK, cid, "abort")
    assert world.state().location["apple"] == "kitchen" and world.state().bodies["robot1"].held == []
    assert not act(world, PICK, cid, "complete")  # aborted stays aborted


def test_an_older_incarnation_is_fenced_at_the_world() -> None:
    world = World(load_scenario("paper_house"))
    walk_to_the_apple(world)
    world.join("robot1", "i2")  # the robot restarted
    reply = world.act(ActRequest(robot="robot1", call=WALK[0], id=new_call_id(), incarnation="i1"))
    assert reply.outcome.halted and "fenced" in (reply.outcome.reason or "")


def test_incarnations_sort_by_start_and_call_ids_are_full_uuids() -> None:
    first = new_incarnation()
    assert new_incarnation() > first or new_incarnation()[:11] == first[:11]
    assert len(new_call_id()) == 32 and new_call_id() != new_call_id()
    assert incarnation_of("onsite/f/robot/r1/alive/abc") == "abc"
    assert incarnation_of("onsite/f/robot/r1/alive") == ""


def test_a_knowledge_file_with_only_this_robots_part_is_enough(tmp_path: Path) -> None:
    sc = load_scenario("paper_house")
    tables = resolve_knowledge("paper_tables", sc)
    save_knowledge({"robot1": tables["robot1"]}, tmp_path)
    assert own_knowledge(str(tmp_path / "robot1.json"), sc, "robot1") == tables["robot1"]
    with pytest.raises(UsageError, match="no entry for robot robot2"):
        own_knowledge(str(tmp_path / "robot1.json"), sc, "robot2")


def test_a_simulated_robot_learns_from_its_own_visits_alone_the_same_knowledge() -> None:
    from onsite.fleet.robot.own_knowledge import learn_own
    from onsite.spatial_concepts import learned_knowledge

    sc = load_scenario("paper_house")
    own = learn_own(sc, "robot2")
    assert own == learned_knowledge(sc)["robot2"]  # as when the whole scenario is learned
    assert learn_own(sc, "robot2") == own  # read back from this robot's own cache file
