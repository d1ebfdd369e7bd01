"""The ``--ros-config`` that matches a simulated ROS 2 robot (``onsite ros2 sim-robot
--write-config FILE``): its interfaces under its namespace ``/<robot>``, its rooms' poses, its
timing (as for ROS 1: ``onsite.ros.sim_config``)."""

from __future__ import annotations

from onsite.core.skills import Skill
from onsite.ros.config import ActionInterface, Manipulation, SkillInterface
from onsite.ros.places import place_poses
from onsite.ros.sim_config import VISION_TOPIC, DetectionKind, SkillsKind, namespace, sim_expected
from onsite.ros2.config import Nav2Navigation, Ros2Config, Ros2PoseSource
from onsite.scenario import Scenario

SKILL_SRV, SKILL_ACTION = "onsite_msgs/srv/Skill", "onsite_msgs/action/Skill"


def sim_config(sc: Scenario, robot: str, time_scale: float,
               detection: DetectionKind = "service", skills: SkillsKind = "service") -> Ros2Config:
    """The config a ``ros2`` backend needs to drive the simulated robot ``robot``."""
    expected = sim_expected(sc, robot, time_scale)

    def service(skill: Skill, leaf: str) -> SkillInterface:
        return SkillInterface(name=leaf, type=SKILL_SRV, timeout=3 * expected[skill] + 5.0)

    def manipulation(skill: Skill, leaf: str) -> Manipulation:
        if skills == "action":
            return Manipulation(action=ActionInterface(name=f"{leaf}_action", type=SKILL_ACTION,
                                                       timeout=3 * expected[skill] + 5.0))
        return Manipulation(service=service(skill, leaf))

    wait = 3 * expected[Skill.OBJECT_DETECTION] + 2.0
    detect = {"topic": SkillInterface(kind="topic", name="detections", timeout=wait),
              "vision": SkillInterface(kind="topic", name=VISION_TOPIC, timeout=wait,
                                       type="vision_msgs/msg/Detection3DArray"),
              }.get(detection) or service(Skill.OBJECT_DETECTION, "detect")
    return Ros2Config(
        namespace=namespace(robot),
        navigation=Nav2Navigation(timeout=3 * expected[Skill.NAVIGATION] + 5.0),
        detection=detect, pick=manipulation(Skill.PICK, "pick"), place=manipulation(Skill.PLACE, "place"),
        pose=Ros2PoseSource(topic="amcl_pose"), places=place_poses(sc.site, robot), expected=expected)
