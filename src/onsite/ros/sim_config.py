"""The ``--ros-config`` that matches a simulated ROS robot (``onsite ros sim-robot
--write-config FILE``): its interfaces under ``/<robot>``, its rooms' poses, its timing."""

from __future__ import annotations

from typing import Literal

from onsite.core.skills import Skill
from onsite.maps import ZoneMap
from onsite.ros.config import (
    ActionInterface,
    Manipulation,
    Navigation,
    PoseSource,
    RosConfig,
    SkillInterface,
)
from onsite.ros.places import place_poses
from onsite.scenario import Scenario

DetectionKind = Literal["service", "topic", "vision"]
"""How a simulated robot's config detects: its detect service, its ``detections`` topic
(``std_msgs/String``) or its ``detected_objects`` topic (vision_msgs)."""
VISION_TOPIC = "detected_objects"
VISION_SCORE = 0.9
"""The score a simulated detector gives what it sees (a real one's threshold lies below it)."""


def class_ids(sc: Scenario) -> dict[str, str]:
    """A simulated detector's class ids (``"0"``, ``"1"``, ...) for the scenario's objects, by
    label order: ROS 1's vision_msgs carry a number, not a label."""
    return {str(i): label for i, label in enumerate(sorted(sc.objects))}
SkillsKind = Literal["service", "action"]


def namespace(robot: str) -> str:
    """Where a simulated robot's interfaces live: ``/<robot>``."""
    return f"/{robot}"


def sim_expected(sc: Scenario, robot: str, time_scale: float) -> dict[Skill, float]:
    """Wall seconds each skill takes at most on the simulated robot (its farthest drive)."""
    spec, settings = sc.robots[robot], sc.simulator
    zmap = ZoneMap.for_robot(sc.site, robot)
    rooms = sc.zone_of(robot).rooms
    far = max((d for a in rooms for b in rooms if (d := zmap.distance(a, b)) != float("inf")),
              default=0.0)
    out = {s: settings.durations.get(s, 0.0) for s in Skill}
    out[Skill.NAVIGATION] += far / (spec.speed or settings.speed)
    return {s: v * time_scale for s, v in out.items()}


def sim_config(sc: Scenario, robot: str, time_scale: float,
               detection: DetectionKind = "service", skills: SkillsKind = "service") -> RosConfig:
    """The config a ``ros1`` backend needs to drive the simulated robot ``robot``."""
    ns = namespace(robot)
    expected = sim_expected(sc, robot, time_scale)

    def service(skill: Skill, leaf: str) -> SkillInterface:
        return SkillInterface(name=f"{ns}/{leaf}", timeout=3 * expected[skill] + 5.0)

    def manipulation(skill: Skill, leaf: str) -> Manipulation:
        if skills == "action":
            return Manipulation(action=ActionInterface(name=f"{ns}/{leaf}_action",
                                                       timeout=3 * expected[skill] + 5.0))
        return Manipulation(service=service(skill, leaf))

    wait = 3 * expected[Skill.OBJECT_DETECTION] + 2.0
    detect = {"topic": SkillInterface(kind="topic", name=f"{ns}/detections", timeout=wait),
              "vision": SkillInterface(kind="topic", name=f"{ns}/{VISION_TOPIC}", timeout=wait,
                                       type="vision_msgs/Detection2DArray", classes=class_ids(sc)),
              }.get(detection) or service(Skill.OBJECT_DETECTION, "detect")
    return RosConfig(
        navigation=Navigation(action=f"{ns}/move_base", timeout=3 * expected[Skill.NAVIGATION] + 5.0),
        detection=detect, pick=manipulation(Skill.PICK, "pick"),
        place=manipulation(Skill.PLACE, "place"),
        pose=PoseSource(topic=f"{ns}/amcl_pose"), places=place_poses(sc.site, robot),
        expected=expected)
