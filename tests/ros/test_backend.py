"""The ros1 backend over real ROS transport against simulated ROS robots on a real roscore."""

from __future__ import annotations

import asyncio
import json
import math
import re
import signal
import subprocess
import sys
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
import yaml
from rosproc import RosMaster, end, wait_for_file

from onsite.core.skills import Pose, Skill, SkillCall
from onsite.ros.backend import Ros1Backend
from onsite.ros.config import ActionInterface, Manipulation, RosConfig, SkillInterface, load_ros_config
from onsite.ros.navigation import GOAL_STATES
from onsite.ros.sim_config import class_ids
from onsite.scenario import load_scenario

pytestmark = pytest.mark.filterwarnings("ignore:notifyAll:DeprecationWarning")  # rospy's own
HERE = Path(__file__).parent
HOUSE = load_scenario("paper_house")


def nav(place: str, pose: Pose | None = None) -> SkillCall:
    return SkillCall(skill=Skill.NAVIGATION, argument=place, pose=pose)


def run(backend: Ros1Backend, *calls: SkillCall) -> list[str]:
    """The reasons of ``calls`` run one after another on a set-up backend ("ok": succeeded)."""
    async def go() -> list[str]:
        await backend.setup()
        return [(await backend.execute(c)).reason or "ok" for c in calls]
    return asyncio.run(go())


def eventually(check: Callable[[], bool], within: float = 5.0) -> None:
    """Return once ``check()`` holds (polled); fail after ``within`` seconds."""
    deadline = time.monotonic() + within
    while not check():
        assert time.monotonic() < deadline, f"not within {within:g} s"
        time.sleep(0.01)


async def goal_state(goals: Any, done: Callable[[str], bool], within: float = 5.0) -> str:
    """The state of the goal of ``goals`` (a ``SimpleActionClient``: LOST before its first) once
    ``done`` holds of it, polled; the last state seen after ``within`` seconds."""
    deadline = time.monotonic() + within
    while True:
        state = GOAL_STATES[goals.get_state()]
        if done(state) or time.monotonic() > deadline:
            return state
        await asyncio.sleep(0.01)


def active(state: str) -> bool:
    """The goal is being worked on (a preempt now preempts it)."""
    return state == "ACTIVE"


def ended(state: str) -> bool:
    """The goal has reached a final state."""
    return state not in ("PENDING", "ACTIVE")


def test_a_navigation_goal_succeeds_and_the_pose_follows(sim_configs: dict[str, Path]) -> None:
    backend = Ros1Backend("robot1", sim_configs["robot1"])
    assert run(backend, nav("kitchen"), nav("dining")) == ["ok", "ok"]
    x, y = HOUSE.rooms["dining"].centre

    def at_dining() -> bool:
        pose = backend.body.pose  # the last amcl_pose may still be on its way
        return pose is not None and math.dist((pose.x, pose.y), (x, y)) < 1e-6
    eventually(at_dining)
    assert backend.body.room == "dining"


def test_the_calls_pose_wins_over_the_configs(sim_configs: dict[str, Path]) -> None:
    x, y = HOUSE.rooms["office_room"].centre
    backend = Ros1Backend("robot1", sim_configs["robot1"])
    assert run(backend, nav("the desk", Pose(x=x, y=y)), nav("the desk")) == [
        "ok", "no pose for place the desk: the robot's knowledge has none and the ROS config's"
        " places do not name it"]


def test_an_aborted_goal_fails_with_the_servers_reason(sim_configs: dict[str, Path]) -> None:
    x, y = HOUSE.rooms["bathroom"].centre  # upstairs: outside robot1's zone
    backend = Ros1Backend("robot1", sim_configs["robot1"])
    [reason] = run(backend, nav("bathroom", Pose(x=x, y=y)))
    assert reason == "navigation to bathroom ABORTED: unreachable: bathroom is outside this robot's zone"


def test_detection_pick_and_place_round_trip(sim_configs: dict[str, Path]) -> None:
    apple = next(o.id for o in HOUSE.objects.values() if o.room == "kitchen")
    backend = Ros1Backend("robot1", sim_configs["robot1"])

    def act(skill: Skill, arg: str) -> SkillCall:
        return SkillCall(skill=skill, argument=arg)
    reasons = run(backend, nav("kitchen"), act(Skill.PICK, "banana"), act(Skill.OBJECT_DETECTION, apple),
                  act(Skill.PICK, apple), nav("entrance"), act(Skill.PLACE, "entrance"),
                  act(Skill.OBJECT_DETECTION, apple), act(Skill.PLACE, "entrance"))
    assert reasons == ["ok", "object not detected here", "ok", "ok", "ok", "ok", "ok", "nothing to place"]
    assert backend.body.held == [] and backend.body.room == "entrance"


def test_detection_on_a_topic_awaits_the_next_detections(sim_configs: dict[str, Path]) -> None:
    config = load_ros_config(sim_configs["robot1"])
    topic = config.detection.model_copy(update={"kind": "topic", "name": "/robot1/detections"})
    backend = Ros1Backend("robot1", RosConfig(**{**dict(config), "detection": topic}))
    here = [o.id for o in HOUSE.objects.values() if o.room == "living_room"]
    reasons = run(backend, nav("living_room"), SkillCall(skill=Skill.OBJECT_DETECTION, argument=here[0]),
                  SkillCall(skill=Skill.OBJECT_DETECTION, argument="unicorn"))
    assert reasons == ["ok", "ok", "object not detected"]


def test_detection_on_vision_msgs_maps_class_ids_and_keeps_a_score_threshold(
        sim_configs: dict[str, Path]) -> None:
    """The sim-robot's detector publishes vision_msgs/Detection2DArray (Noetic's: a number as the
    class, score 0.9): the config's classes name them; below min_score nothing is detected."""
    config = load_ros_config(sim_configs["robot1"])
    here = sorted(o.id for o in HOUSE.objects.values() if o.room == "living_room")
    vision = SkillInterface(kind="topic", name="/robot1/detected_objects", timeout=5,
                            type="vision_msgs/Detection2DArray", classes=class_ids(HOUSE))
    backend = Ros1Backend("robot1", RosConfig(**{**dict(config), "detection": vision}))
    assert run(backend, nav("living_room"), SkillCall(skill=Skill.OBJECT_DETECTION, argument=here[0]),
               SkillCall(skill=Skill.OBJECT_DETECTION, argument="unicorn")) == [
        "ok", "ok", "object not detected"]
    strict = vision.model_copy(update={"min_score": 0.95})
    backend = Ros1Backend("robot1", RosConfig(**{**dict(config), "detection": strict}))
    assert run(backend, SkillCall(skill=Skill.OBJECT_DETECTION, argument=here[0])) == ["object not detected"]


def test_vision_msgs_built_here_have_the_md5_sums_of_noetics() -> None:
    """Built from the shipped definitions, as a real detector's: the md5 sum others publish for
    vision_msgs/Detection2DArray, and rosbags' own for the sensor_msgs they name."""
    from rosbags.typesys import Stores, get_typestore

    from onsite.ros.runtime import ros_module
    from onsite.ros.vision_types import concatenated, vision_message

    assert vision_message("vision_msgs/Detection2DArray")._md5sum == "402071f61477de256df9f1aa45e6e4c8"
    store = get_typestore(Stores.ROS1_NOETIC)
    for name in ("sensor_msgs/Image", "sensor_msgs/PointCloud2"):
        built = ros_module("genpy.dynamic").generate_dynamic(name, concatenated(name))[name]
        assert built._md5sum == store.generate_msgdef(name.replace("/", "/msg/"), ros_version=1)[1]


async def _preempted(backend: Ros1Backend, how: str) -> tuple[str, str]:
    await backend.setup()
    assert (await backend.execute(nav("front_of_stairs"))).reason is None
    assert backend._nav is not None  # its move_base client
    goals = backend._nav.client
    call = nav("parent_room")
    if how == "deadline":
        with pytest.raises(TimeoutError):
            await asyncio.wait_for(backend.execute(call), 0.4)
        return "cancelled", await goal_state(goals, ended)
    task = asyncio.ensure_future(backend.execute(call))
    assert await goal_state(goals, active) == "ACTIVE"
    await backend.cancel()
    outcome = await asyncio.wait_for(task, 5)
    return outcome.reason or "ok", await goal_state(goals, ended)


def test_a_deadline_preempts_the_goal(sim_configs: dict[str, Path]) -> None:
    backend = Ros1Backend("robot2", sim_configs["robot2"])
    assert asyncio.run(_preempted(backend, "deadline")) == ("cancelled", "PREEMPTED")
    assert backend.body.room == "front_of_stairs"


def test_a_cancel_preempts_the_goal_and_fails_the_call(sim_configs: dict[str, Path]) -> None:
    backend = Ros1Backend("robot2", sim_configs["robot2"])
    assert asyncio.run(_preempted(backend, "cancel")) == (
        "navigation to parent_room PREEMPTED: goal cancelled", "PREEMPTED")


def test_a_dead_master_halts_the_robot_within_the_liveness_period(tmp_path: Path) -> None:
    ros = RosMaster(tmp_path).up(core="rosmaster")  # roscore's master alone: it starts faster
    try:
        config = tmp_path / "robot2.yaml"
        wait_for_file(config, ros.sim_robot("robot2", 1.0, config))
        probe = subprocess.Popen([sys.executable, str(HERE / "goal_probe.py"), str(config)],
                                 stdout=subprocess.PIPE, text=True, env=ros.env)
        assert probe.stdout is not None and probe.stdout.readline().strip() == "sent"
        ros.kill_master()
        struck = time.monotonic()
        result = json.loads(probe.stdout.readline())
        assert time.monotonic() - struck < 3.0
        probe.wait(timeout=10)
    finally:
        ros.stop()
    assert result["halted"] and "the ROS master at http://127.0.0.1" in result["reason"]


def test_a_missing_config_or_ros_config_without_ros_backend_is_one_line() -> None:
    from onsite.errors import UsageError
    from onsite.fleet.robot.robot_process import user_backend

    with pytest.raises(UsageError, match="needs its ROS config file") as err:
        user_backend("ros1", "robot1")
    assert err.value.param == "ros_config"


def as_actions(config_file: Path) -> RosConfig:
    """The simulated robot's config with pick and place as its ``SkillAction`` servers."""
    config = load_ros_config(config_file)
    ns = config.navigation.action.rsplit("/", 1)[0]
    return config.model_copy(update={
        skill: Manipulation(action=ActionInterface(name=f"{ns}/{skill}_action", timeout=30))
        for skill in ("pick", "place")})


def test_pick_and_place_as_actions_succeed_and_an_aborted_pick_says_why(
        sim_configs: dict[str, Path]) -> None:
    apple = [o.id for o in HOUSE.objects.values() if o.room == "kitchen"][1]  # the first is moved above
    backend = Ros1Backend("robot1", as_actions(sim_configs["robot1"]))

    def act(skill: Skill, arg: str) -> SkillCall:
        return SkillCall(skill=skill, argument=arg)
    reasons = run(backend, nav("kitchen"), act(Skill.PICK, "banana"), act(Skill.OBJECT_DETECTION, apple),
                  act(Skill.PICK, apple), nav("entrance"), act(Skill.PLACE, "entrance"),
                  act(Skill.PLACE, "entrance"))
    assert reasons == ["ok", "pick banana ABORTED: object not detected here", "ok", "ok", "ok", "ok",
                       "place entrance ABORTED: nothing to place"]
    assert backend.body.held == [] and backend.body.room == "entrance"


@pytest.mark.parametrize("how", ["cancel", "deadline"])
def test_a_cancel_or_a_deadline_preempts_a_pick_goal(sim_configs: dict[str, Path], how: str) -> None:
    backend = Ros1Backend("robot2", as_actions(sim_configs["robot2"]))
    pick = SkillCall(skill=Skill.PICK, argument="banana")  # 8 s x 0.2: long enough to preempt

    async def go() -> tuple[str, str]:
        await backend.setup()
        goals = backend._actions[Skill.PICK].client
        task = asyncio.ensure_future(backend.execute(pick))
        assert await goal_state(goals, active) == "ACTIVE"
        if how == "cancel":
            await backend.cancel()
            reason = (await asyncio.wait_for(task, 5)).reason or "ok"
        else:
            task.cancel()
            with pytest.raises(asyncio.CancelledError):
                await task
            reason = "cancelled"
        return reason, await goal_state(goals, ended)
    expected = "pick banana PREEMPTED: goal cancelled" if how == "cancel" else "cancelled"
    assert asyncio.run(go()) == (expected, "PREEMPTED")


def test_the_skill_action_family_is_built_as_genaction_builds_actionlibs_test_action(
        master: RosMaster) -> None:
    from onsite.ros.runtime import ros_module
    from onsite.ros.skill_action import build_action, skill_action

    shipped = ros_module("actionlib.msg")
    built = build_action("actionlib/Test", "int32 goal\n", "int32 result\n", "int32 feedback\n")
    names = ("TestAction", "TestActionGoal", "TestActionResult", "TestActionFeedback", "TestGoal",
             "TestResult", "TestFeedback")
    assert [built[f"actionlib/{n}"]._md5sum for n in names] == [getattr(shipped, n)._md5sum for n in names]
    goal = skill_action()["SkillAction"]().action_goal.goal
    assert goal.__slots__ == ["argument"] and skill_action()["SkillResult"]().__slots__ == [
        "success", "message"]


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_a_signal_mid_goal_aborts_it_for_its_client_and_ends_the_sim_robot(
        sure_house: Path, tmp_path: Path, sig: signal.Signals) -> None:
    ros = RosMaster(tmp_path).up(core="rosmaster")  # its own: no other robot2 on it
    config = tmp_path / "robot2.yaml"
    sim = ros.sim_robot("robot2", 1.0, config, "--scenario", str(sure_house))
    try:
        wait_for_file(config, sim)
        probe = subprocess.Popen([sys.executable, str(HERE / "goal_probe.py"), str(config)],
                                 stdout=subprocess.PIPE, text=True, env=ros.env)
        assert probe.stdout is not None and probe.stdout.readline().strip() == "sent"
        sim.send_signal(sig)
        struck = time.monotonic()
        sim.wait(timeout=10)
        ended_in = time.monotonic() - struck
        reason = json.loads(probe.stdout.readline())["reason"]
        probe.wait(timeout=10)
    finally:
        end([sim])
        ros.stop()
    assert reason == "navigation to parent_room ABORTED: stopped: the robot is shutting down"
    assert ended_in < 5.0 and sim.returncode == 0  # it ends (about 1 s), it does not hang
    log = (tmp_path / "sim-robot2.log").read_text()
    assert "Traceback" not in log and "closed topic" not in log


@pytest.mark.parametrize(("change", "said"), [
    ({"request": "label"}, "object_detection: onsite_msgs/Skill has no field 'label' for request "
                           "(its fields: argument); name one of them"),
    ({"message": "why"}, "has no field 'why' for message (its fields: success, message)"),
    ({"type": "no_such_msgs/Detect"}, "unknown ROS service type 'no_such_msgs/Detect'"),
])
def test_a_service_the_robot_cannot_call_stops_it_at_setup(sim_configs: dict[str, Path],
                                                          change: dict[str, str], said: str) -> None:
    from onsite.errors import UsageError

    config = load_ros_config(sim_configs["robot1"])
    detection = config.detection.model_copy(update=change)
    backend = Ros1Backend("robot1", RosConfig(**{**dict(config), "detection": detection}))
    with pytest.raises(UsageError, match=re.escape(said)):
        asyncio.run(backend.setup())


@pytest.mark.parametrize(("where", "value"), [
    ("liveness_period", ".inf"), ("liveness_period", "1.0e-300"), ("connect_timeout", "0"),
    ("connect_timeout", "true"), ("connect_timeout", "'1.0'"), ("navigation.timeout", ".inf"),
    ("expected.navigation", ".nan"), ("places.kitchen.x", "1.0e+9"), ("detection.timeout", "-1"),
    ("capacity", "0"), ("capacity", "'2'"), ("capacity", "1000"),
])
def test_a_ros_config_number_out_of_range_is_one_line(sim_configs: dict[str, Path], tmp_path: Path,
                                                      where: str, value: str) -> None:
    from onsite.errors import UsageError

    data = yaml.safe_load(sim_configs["robot1"].read_text())
    *parents, key = where.split(".")
    node = data
    for name in parents:
        node = node.setdefault(name, {})
    node[key] = yaml.safe_load(value)
    if parents[:1] == ["places"]:
        node.setdefault("y", 0.0)  # a whole pose: only x is out of range
    path = tmp_path / "robot1.yaml"
    path.write_text(yaml.safe_dump(data))
    with pytest.raises(UsageError, match=f"ROS config {re.escape(str(path))}: .*{key}") as err:
        load_ros_config(path)
    assert "\n" not in str(err.value)


def test_a_ros_config_that_is_not_yaml_is_one_line(tmp_path: Path) -> None:
    from onsite.errors import UsageError

    path = tmp_path / "robot1.yaml"
    path.write_text("navigation:\n  timeout: 3\n detection: [\n")
    with pytest.raises(UsageError, match=r"robot1.yaml:\d+: not valid YAML") as err:
        load_ros_config(path)
    assert "\n" not in str(err.value)


def _with(config: RosConfig, **changes: Any) -> RosConfig:
    return RosConfig(**{**dict(config), **changes})


def test_the_pose_comes_from_tf_when_the_config_says_so(master: RosMaster,
                                                        sim_configs: dict[str, Path]) -> None:
    """Debian's static_transform_publisher says where the robot's base is on the map."""
    from onsite.ros.config import PoseSource, TfFrames

    publisher = master.start("tf", "/usr/lib/tf2_ros/static_transform_publisher", "1.5", "2.5",
                             "0", "0.5", "0", "0", "map", "robot1_base")
    try:
        config = _with(load_ros_config(sim_configs["robot1"]),
                       pose=PoseSource(tf=TfFrames(map="map", base="robot1_base")))
        backend = Ros1Backend("robot1", config)
        asyncio.run(backend.setup())

        def placed() -> bool:
            pose = backend.body.pose
            return pose is not None and math.dist((pose.x, pose.y), (1.5, 2.5)) < 1e-9
        eventually(placed)
        assert backend.body.pose is not None and abs(backend.body.pose.yaw - 0.5) < 1e-9
        asyncio.run(backend.close())
    finally:
        end([publisher])


def test_a_service_that_is_not_there_stops_the_robot_at_setup(sim_configs: dict[str, Path]) -> None:
    from onsite.errors import UsageError

    config = load_ros_config(sim_configs["robot1"])
    config = _with(config, connect_timeout=0.3,
                   detection=config.detection.model_copy(update={"name": "/nobody/detect"}))
    with pytest.raises(UsageError, match=re.escape("robot1: no object_detection service "
                                                   "/nobody/detect within 0.3 s")):
        asyncio.run(Ros1Backend("robot1", config).setup())


def test_a_trigger_service_takes_no_argument(sim_configs: dict[str, Path]) -> None:
    """``request: ""`` calls a service without a request field (std_srvs/Trigger); naming a
    field it lacks is refused at setup, naming the fields it has."""
    from onsite.errors import UsageError
    from onsite.ros.runtime import init_node, ros_module

    rospy, srv = init_node("onsite_test"), ros_module("std_srvs.srv")
    asked: list[object] = []

    def answer(request: Any) -> Any:
        asked.append(request)
        return srv.TriggerResponse(success=True, message="")
    server = rospy.Service("/robot1_test/trigger", srv.Trigger, answer)
    try:
        config = load_ros_config(sim_configs["robot1"])
        trigger = {"name": "/robot1_test/trigger", "type": "std_srvs/Trigger", "request": ""}
        backend = Ros1Backend("robot1", _with(config, detection=config.detection.model_copy(
            update=trigger)))
        assert run(backend, SkillCall(skill=Skill.OBJECT_DETECTION, argument="apple")) == ["ok"]
        assert len(asked) == 1
        wrong = _with(config, detection=config.detection.model_copy(
            update={**trigger, "request": "argument"}))
        with pytest.raises(UsageError, match="std_srvs/Trigger has no field 'argument' for "
                                             "request \\(its fields: none\\)"):
            asyncio.run(Ros1Backend("robot1", wrong).setup())
    finally:
        server.shutdown()


def test_a_robot_says_what_it_can_hold_from_its_config(sim_configs: dict[str, Path]) -> None:
    from onsite.fleet.robot.own_site import scenario_part
    from onsite.fleet.robot.robot_process import RobotOptions, robot_info
    from onsite.fleet.wire.session import Endpoints
    from onsite.knowledge_sets import paper_tables

    backend = Ros1Backend("robot1", _with(load_ros_config(sim_configs["robot1"]), capacity=2))
    options = RobotOptions(robot="robot1", scenario="paper_house", endpoints=Endpoints(),
                           backend="ros1")
    knows = paper_tables()["robot1"]
    info = robot_info(scenario_part(HOUSE.site, "robot1", backend.capacity), knows, options, {})
    assert backend.capacity == 2 and info.spec.capacity == 2
    assert robot_info(scenario_part(HOUSE.site, "robot1"), knows, options, {}).spec.capacity == 1


def test_an_earlier_goals_late_transition_is_let_pass_without_an_error(
        sim_configs: dict[str, Path], monkeypatch: pytest.MonkeyPatch) -> None:
    """A goal cancelled on a deadline is left for the next: its PREEMPTED status arriving later
    logged actionlib's "Got a transition callback on a goal handle that we're not tracking"."""
    from onsite.ros.goals import GoalClient
    from onsite.ros.runtime import init_node, ros_module

    rospy = init_node("onsite_test_goals")
    errors: list[str] = []
    monkeypatch.setattr(rospy, "logerr", lambda text, *args: errors.append(text % args if args else text))
    goals = GoalClient("/robot1/move_base", ros_module("move_base_msgs.msg").MoveBaseAction, 0.5)

    class Earlier:  # a goal handle that is not the one being tracked
        comm_state_machine = object()

        def __eq__(self, other: object) -> bool:
            return False

    goals.client._handle_transition(Earlier())
    goals.client._handle_feedback(Earlier(), None)
    assert errors == []


def test_a_pick_that_takes_the_objects_pose_gets_where_a_detection_3d_saw_it(
        sim_configs: dict[str, Path]) -> None:
    """A detector publishing Detection3DArray (the apple at the kitchen's spot); a pick action
    whose goal is a PoseStamped (here the robot's move_base: the arm's stand-in) gets that pose,
    and the robot ends there; before any detection the pick is refused."""
    import threading

    from onsite.ros.runtime import init_node
    from onsite.ros.vision_types import vision_message

    rospy = init_node("onsite_test_detector")
    config = load_ros_config(sim_configs["robot1"])
    kitchen = config.places["kitchen"]
    topic, kind = "/robot1/seen_3d", vision_message("vision_msgs/Detection3DArray")
    detector = rospy.Publisher(topic, kind, queue_size=1)
    stop = threading.Event()

    def publish() -> None:
        while not stop.wait(0.02):
            msg = kind()
            msg.header.frame_id = "map"
            found = vision_message("vision_msgs/Detection3D")()
            hypothesis = vision_message("vision_msgs/ObjectHypothesisWithPose")()
            hypothesis.id, hypothesis.score = 7, 0.9
            hypothesis.pose.pose.position.x, hypothesis.pose.pose.position.y = kitchen.x, kitchen.y
            hypothesis.pose.pose.orientation.w = 1.0
            found.results = [hypothesis]
            msg.detections = [found]
            detector.publish(msg)

    seen = SkillInterface(kind="topic", name=topic, type="vision_msgs/Detection3DArray", timeout=5,
                          classes={"7": "apple"})
    arm = Manipulation(action=ActionInterface(
        name=config.navigation.action, type="move_base_msgs/MoveBaseAction", goal="", pose="target_pose",
        success="", message="", timeout=10))
    backend = Ros1Backend("robot1", RosConfig(**{**dict(config), "detection": seen, "pick": arm}))
    thread = threading.Thread(target=publish, daemon=True)
    thread.start()
    try:
        reasons = run(backend, nav("entrance"), SkillCall(skill=Skill.PICK, argument="apple"),
                      SkillCall(skill=Skill.OBJECT_DETECTION, argument="apple"),
                      SkillCall(skill=Skill.PICK, argument="apple"))
    finally:
        stop.set()
        thread.join(timeout=2)
    assert reasons[0] == "ok" and reasons[1].startswith("pick apple: no pose of it was detected")
    assert reasons[2:] == ["ok", "ok"], reasons
    assert backend.body.pose is not None
    assert [backend.body.pose.x, backend.body.pose.y] == pytest.approx([kitchen.x, kitchen.y])
