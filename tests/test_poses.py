"""Places are poses: learned places, scenario rooms and navigation calls carry a target pose."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from helpers import tiny_knowledge, tiny_scenario, tiny_scenario_dict, write_scenario
from onsite.context import planning_view
from onsite.core.skills import Outcome, Pose, Skill, SkillCall
from onsite.errors import UsageError
from onsite.knowledge import load_knowledge_file
from onsite.planning.sequence.grounded import GroundedSequencer
from onsite.planning.types import make_subtasks
from onsite.scenario import load_scenario
from onsite.sim.household import SimulatedHousehold
from onsite.spatial_concepts import learned_knowledge
from onsite.spatial_concepts.learn_knowledge import learn
from onsite.spatial_concepts.sessions import generate_sessions


def test_every_learned_place_has_a_pose_inside_its_room() -> None:
    sc = load_scenario("paper_house")
    for robot, k in learned_knowledge(sc, seed=0).items():
        for place in k.places:
            assert place.pose is not None and place.poses[0] == place.pose, (robot, place.name)
            assert sc.rooms[place.name].contains(place.pose.x, place.pose.y), (robot, place)
            if len(place.poses) == 1:  # one region: its mean
                assert [place.pose.x, place.pose.y] == place.mean


def test_a_name_over_two_spots_drives_to_its_heaviest_region() -> None:
    """paper_house's living room is learned as two regions: ``pose`` is one of their means, not
    the moment-matched mean between them."""
    k = learned_knowledge(load_scenario("paper_house"), seed=0)["robot1"]
    two = [p for p in k.places if len(p.poses) > 1]
    assert two, "expected a place of two regions in this log"
    place = two[0]
    assert place.pose == place.poses[0] and place.mean != [place.pose.x, place.pose.y]


def test_a_log_in_centimetres_gives_poses_in_metres() -> None:
    """The learner's priors follow the log's scale: the same log in centimetres, told its unit,
    gives the same places at the same poses in metres (the Gaussians stay in the log's units)."""
    sc = load_scenario("paper_house")
    metres = generate_sessions(sc, "robot1", seed=0, visits=8)
    cm = [o.model_copy(update={"x": o.x * 100, "y": o.y * 100}) for o in metres]
    words = sc.zone_of("robot1").rooms
    want = learn("robot1", metres, place_words=words, seed=0).knowledge
    got = learn("robot1", cm, place_words=words, seed=0, unit=100).knowledge
    assert got.source["unit"] == 100 and want.source["unit"] == 1.0
    assert got.place_names() == want.place_names()
    for a, b in zip(got.places, want.places, strict=True):
        assert len(a.poses) == len(b.poses)
        for p, q in zip(a.poses, b.poses, strict=True):
            assert (p.x, p.y) == pytest.approx((q.x, q.y), abs=1e-3)
        assert a.mean == pytest.approx([100 * v for v in b.mean or []], abs=0.1)


@pytest.mark.parametrize("unit", [0.0, -1.0, float("nan")])
def test_a_bad_unit_is_a_usage_error(unit: float) -> None:
    sc = load_scenario("paper_house")
    with pytest.raises(UsageError, match="units per metre") as err:
        learn("robot1", generate_sessions(sc, "robot1", seed=0, visits=2), unit=unit)
    assert err.value.param == "unit"


def test_an_old_knowledge_file_without_poses_still_loads(tmp_path: Path) -> None:
    old = {"robot": "r1", "places": [
        {"id": "p1", "name": "a_den", "words": {"a_den": 1.0}, "mean": [5.1, 0.9],
         "covariance": [[0.1, 0.0], [0.0, 0.1]]},
        {"id": "p2", "name": "a_hall", "words": {"a_hall": 1.0}}],
        "objects": {"apple": {"marginal": 0.2, "presence": {"a_den": 1.0}}}}
    path = tmp_path / "r1.json"
    path.write_text(json.dumps(old))
    k = load_knowledge_file(path)["r1"]
    assert k.places[0].pose == Pose(x=5.1, y=0.9) and k.places[0].poses == [Pose(x=5.1, y=0.9)]
    assert k.places[1].pose is None and k.places[1].poses == []
    again = json.loads(k.to_json())["places"][0]
    assert again["pose"] == {"x": 5.1, "y": 0.9, "yaw": 0.0, "frame": "map"}


def test_a_room_pose_is_given_or_the_centre(tmp_path: Path) -> None:
    data = tiny_scenario_dict()
    data["zones"][0]["rooms"][1]["pose"] = {"x": 3.5, "y": 1.5, "yaw": 1.57}
    sc = load_scenario(write_scenario(tmp_path, data))
    assert sc.rooms["a_kitchen"].navigation_pose == Pose(x=3.5, y=1.5, yaw=1.57)
    assert sc.rooms["a_den"].navigation_pose == Pose(x=5.0, y=1.0)


@pytest.mark.parametrize(("pose", "problem"), [
    ({"x": 1, "y": 1, "theta": 2}, "theta"), ({"x": 1}, "y"), ({"x": 1, "y": 1, "yaw": 9}, "yaw")])
def test_a_bad_room_pose_is_one_line(tmp_path: Path, pose: dict[str, float], problem: str) -> None:
    data = tiny_scenario_dict()
    data["zones"][0]["rooms"][0]["pose"] = pose
    with pytest.raises(UsageError, match=problem) as err:
        load_scenario(write_scenario(tmp_path, data))
    assert "\n" not in str(err.value) and "pose" in str(err.value)


def _deliver(seq: GroundedSequencer) -> list[SkillCall]:
    calls = []
    while (call := seq.next_call()) is not None:
        calls.append(call)
        seq.observe(call, Outcome.success())
    return calls


def test_navigation_calls_carry_the_learned_pose_else_the_rooms(tmp_path: Path) -> None:
    sc = tiny_scenario(tmp_path)
    knowledge = tiny_knowledge()
    den = knowledge["r1"].places[2].model_copy(update={"pose": Pose(x=4.5, y=0.5, yaw=3.0)})
    knowledge["r1"].places[2] = den
    seq = GroundedSequencer(planning_view(sc.site, knowledge).robots["r1"])
    seq.add(make_subtasks(["apple"])[0])
    navigation = [c for c in _deliver(seq) if c.skill is Skill.NAVIGATION]
    assert [(c.argument, c.pose) for c in navigation] == [
        ("a_den", Pose(x=4.5, y=0.5, yaw=3.0)),  # learned
        ("a_hall", sc.rooms["a_hall"].navigation_pose)]  # the gather room: no learned pose


def test_the_simulated_robot_stands_at_the_pose_it_drove_to(tmp_path: Path) -> None:
    sc = tiny_scenario(tmp_path)
    robot = SimulatedHousehold(sc).robot("r1")
    assert robot.pose == sc.rooms["a_hall"].navigation_pose
    target = Pose(x=2.5, y=1.5, yaw=0.5)
    assert robot.act(SkillCall(skill=Skill.NAVIGATION, argument="a_kitchen", pose=target)).ok
    assert robot.pose == target
    assert robot.act(SkillCall(skill=Skill.NAVIGATION, argument="a_den")).ok
    assert robot.pose == sc.rooms["a_den"].navigation_pose
    assert not robot.act(SkillCall(skill=Skill.NAVIGATION, argument="nowhere", pose=target)).ok
    assert robot.pose == sc.rooms["a_den"].navigation_pose  # a failed drive stays put


def test_learn_unit_on_the_command_line(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from helpers import cli_one_line_error
    from onsite.cli import run_cli
    from onsite.spatial_concepts import write_observations

    sc = load_scenario("paper_house")
    log = tmp_path / "cm.jsonl"
    write_observations([o.model_copy(update={"x": o.x * 100, "y": o.y * 100})
                        for o in generate_sessions(sc, "robot1", seed=0, visits=4)], log)
    assert run_cli(["learn", "--observations", str(log), "--robot", "hsr", "--unit", "100",
                    "--json"]) == 0
    places = json.loads(capsys.readouterr().out)["hsr"]["places"]
    assert all(0 <= p["pose"]["x"] <= 11 and 0 <= p["pose"]["y"] <= 9 for p in places), places
    line = cli_one_line_error(capsys, "learn", "--unit", "100")
    assert "--unit go with --observations FILE or --bag PATH" in line
