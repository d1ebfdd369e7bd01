"""`onsite ros sim-robot`: the simulated household's robot behind real ROS 1 interfaces (rospy
is imported only when the command runs); `onsite ros msgs`: onsite's message types as a package
folder that ROS's own tools can read."""

from __future__ import annotations

import signal
import threading
from pathlib import Path
from typing import Annotated, Literal

import typer

from onsite.cli.app import ScenarioOpt, seed_option, sub_app
from onsite.cli.output import note
from onsite.cli.robot import TimeScaleOpt

ros_app = sub_app("ros", "ROS 1 robots: a simulated one to try the ROS path on.")


@ros_app.command("sim-robot")
def sim_robot_command(
    robot: Annotated[str, typer.Option("--robot", metavar="ID", help="The robot's id, as in the scenario.")],
    scenario: ScenarioOpt,
    time_scale: TimeScaleOpt = 1.0,
    write_config: Annotated[Path | None, typer.Option(
        "--write-config", metavar="FILE", dir_okay=False, show_default=False,
        help="Write the matching --ros-config file for `onsite robot serve --backend ros1`.")]
    = None,
    detection: Annotated[str, typer.Option(
        "--detection", metavar="service|topic|vision",
        help="How the written config detects objects: the detect service, the detections topic "
             "(std_msgs/String) or the detected_objects topic (vision_msgs/Detection2DArray).")]
    = "service",
    skills: Annotated[str, typer.Option(
        "--skills", metavar="service|action",
        help="How the written config picks and places: the services or the action servers.")]
    = "service",
    seed: Annotated[int, seed_option("for the simulated skills' failures")] = 0,
) -> None:
    """Serve one simulated robot on the ROS master (ROS_MASTER_URI) until SIGINT/SIGTERM."""
    from onsite.errors import UsageError
    from onsite.fleet.robot.robot_process import RobotOptions, check_simulated
    from onsite.fleet.wire.session import Endpoints
    from onsite.ros.config import dump_ros_config
    from onsite.ros.sim_config import DetectionKind, sim_config
    from onsite.ros.sim_robot import serve_sim_robot

    if detection not in ("service", "topic", "vision"):
        raise UsageError("use service, topic or vision", param="detection")
    if skills not in ("service", "action"):
        raise UsageError("use service or action", param="skills")
    sc = check_simulated(RobotOptions(robot=robot, scenario=scenario, endpoints=Endpoints(),
                                      time_scale=time_scale))
    if write_config is not None:
        kind: DetectionKind = "vision" if detection == "vision" else "topic" if detection == "topic" \
            else "service"
        how: Literal["service", "action"] = "action" if skills == "action" else "service"
        dump_ros_config(sim_config(sc, robot, time_scale, kind, how), write_config)
        note(f"wrote {write_config}: onsite robot serve --robot {robot} --backend ros1 "
             f"--ros-config {write_config}")
    stop = threading.Event()
    for sig in (signal.SIGTERM, signal.SIGINT):
        signal.signal(sig, lambda *_: stop.set())
    serve_sim_robot(sc, robot, time_scale, seed, stop)


@ros_app.command("msgs")
def msgs_command(
    out: Annotated[Path, typer.Option(
        "--out", metavar="DIR", file_okay=False,
        help="The folder to write the onsite_msgs package into (put it on ROS_PACKAGE_PATH).")],
) -> None:
    """Write onsite's message types (the Skill service and action) as a ROS package folder, so
    that rossrv show, rosservice call and rostopic echo know them."""
    from onsite.ros.msgs_package import write_msgs_package

    package = write_msgs_package(out)
    note(f"wrote {package}: export ROS_PACKAGE_PATH={out.resolve()}:$ROS_PACKAGE_PATH")
