"""`onsite ros2 setup`: build and install the ROS 2 interfaces onsite uses (Nav2's NavigateToPose,
onsite's skill service and action) into the active environment; `onsite ros2 sim-robot`: the
simulated household's robot behind real ROS 2 interfaces. rclpy is imported only when they run."""

from __future__ import annotations

import signal
import threading
from pathlib import Path
from typing import Annotated, Literal

import typer

from onsite.cli.app import ScenarioOpt, seed_option, sub_app
from onsite.cli.output import note
from onsite.cli.robot import TimeScaleOpt

ros2_app = sub_app("ros2", "ROS 2 robots: their interfaces, and a simulated one to try the path on.")


@ros2_app.command("setup")
def setup_command(
    jobs: Annotated[int | None, typer.Option(
        "--jobs", metavar="N", min=1, max=64, show_default=False,
        help="Parallel compile jobs (default: one per core).")] = None,
) -> None:
    """Build Nav2's NavigateToPose and onsite's skill interfaces from their text (cmake and g++
    with the ros2 extra's tool chain) into this environment; a few seconds when already built,
    nothing to build when a sourced ROS 2 has them."""
    from onsite.cache_dirs import cache_dir
    from onsite.ros2.build import setup_interfaces
    from onsite.ros2.runtime import profile_file, rclpy

    rclpy()
    for found in setup_interfaces(cache_dir("ros2"), jobs):
        note(f"{found.package}: {found.how} ({found.where})")
    note(f"Fast DDS profile: {profile_file()} (used unless FASTDDS_DEFAULT_PROFILES_FILE names yours)")


@ros2_app.command("sim-robot")
def sim_robot_command(
    robot: Annotated[str, typer.Option("--robot", metavar="ID", help="The robot's id, as in the scenario.")],
    scenario: ScenarioOpt,
    time_scale: TimeScaleOpt = 1.0,
    write_config: Annotated[Path | None, typer.Option(
        "--write-config", metavar="FILE", dir_okay=False, show_default=False,
        help="Write the matching --ros-config file for `onsite robot serve --backend ros2`.")] = None,
    detection: Annotated[Literal["service", "topic", "vision"], typer.Option(
        "--detection", help="How the written config detects: the detect service, the detections "
                            "topic (std_msgs/msg/String) or detected_objects "
                            "(vision_msgs/msg/Detection3DArray).")]
    = "service",
    skills: Annotated[Literal["service", "action"], typer.Option(
        "--skills", help="How the written config picks and places: the services or the action servers.")]
    = "service",
    seed: Annotated[int, seed_option("for the simulated skills' failures")] = 0,
) -> None:
    """Serve one simulated robot over ROS 2 (ROS_DOMAIN_ID, ROS_AUTOMATIC_DISCOVERY_RANGE) until
    SIGINT/SIGTERM: Nav2's navigate_to_pose, its skills as services and actions, under /ID."""
    from onsite.errors import UsageError
    from onsite.ros.config import dump_ros_config
    from onsite.ros2.runtime import rclpy
    from onsite.ros2.sim_config import sim_config
    from onsite.ros2.sim_robot import serve_sim_robot
    from onsite.scenario import load_scenario

    rclpy()
    sc = load_scenario(scenario)
    if robot not in sc.robots:
        raise UsageError(f"no robot {robot!r} in the scenario (its robots: {', '.join(sc.robots)})",
                         param="robot")
    stop = threading.Event()
    for sig in (signal.SIGTERM, signal.SIGINT):
        signal.signal(sig, lambda *_: stop.set())
    ready = None
    if write_config is not None:
        config, path = sim_config(sc, robot, time_scale, detection, skills), write_config

        def ready() -> None:
            dump_ros_config(config, path)
            note(f"wrote {path}: onsite robot serve --robot {robot} --backend ros2 --ros-config {path}")
    serve_sim_robot(sc, robot, time_scale, seed, stop, ready)
