"""`onsite ros2 setup`: build and install the ROS 2 interfaces onsite uses (Nav2's NavigateToPose,
onsite's skill service and action) into the active environment; `onsite ros2 sim-robot`: the
simulated household's robot behind real ROS 2 interfaces. rclpy is imported only when they run."""

from __future__ import annotations

from typing import Annotated

import typer

from onsite.cli.app import sub_app
from onsite.cli.output import note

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
