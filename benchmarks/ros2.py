"""The ROS 2 path's costs on loopback: goal and service round trips over DDS, discovery time,
the demo's makespan; beside the same figures for ROS 1 (``benchmarks/ros.py``, when installed).

    python benchmarks/ros2.py [--calls 200] [--scales 0.2,0.05] [--planner grounded] [--no-ros1]

Needs the ros2 extra and ``onsite ros2 setup``. Every process runs in a domain of its own with
``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST`` and onsite's Fast DDS profile.
1. Round trip over DDS (a ``ros2`` backend in this process -> a simulated ROS 2 robot at time
   scale 1e-6 and back): a ``NavigateToPose`` goal and a ``detect`` service call, median/p99.
2. Discovery: from a new process's node to its ``NavigateToPose`` server found (5 processes).
3. The demo's wall makespan / (simulated makespan x time scale) over two simulated ROS 2 robots,
   each behind ``onsite robot serve --backend ros2`` on a Zenoh fleet (goal <= 1.1).
Ends with one JSON line: figures (ROS 1's under ``ros1``), seed, scenario, knowledge, planner
and configuration.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from fleet import DEMO, demo_ratio, free_endpoint, timed_run
from onsite.core.skills import Skill, SkillCall
from onsite.fleet.run.coordinator import Fleet
from onsite.fleet.wire.session import Endpoints
from onsite.knowledge_sets import resolve_knowledge
from onsite.pipeline import run_simulated
from onsite.planning.planners.registry import make_planner
from onsite.ros2.backend import Ros2Backend
from onsite.scenario import load_scenario
from ros import ROBOTS, Procs, own_files, robots_live, wait_for

HERE = Path(__file__).parent
PROBE = """
import sys, time
began = time.monotonic()
from onsite.ros2.runtime import node, interface
from rclpy.action import ActionClient
made = node("onsite_probe")
found = time.monotonic()
client = ActionClient(made, interface("nav2_msgs/action/NavigateToPose"), sys.argv[1])
ok = client.wait_for_server(timeout_sec=30)
print(time.monotonic() - found if ok else -1, found - began)
"""


def sims(procs: Procs, scale: float) -> dict[str, Path]:
    """A simulated ROS 2 robot per robot at ``scale``; their written configs."""
    configs = {r: procs.folder / f"{r}-{scale:g}.yaml" for r in ROBOTS}
    for robot, path in configs.items():
        path.unlink(missing_ok=True)
        procs.onsite(f"sim-{robot}", "ros2", "sim-robot", "--robot", robot, "--time-scale",
                     f"{scale:g}", "--write-config", str(path))
    for path in configs.values():
        wait_for(str(path), path.exists)
    return configs


def percentiles(name: str, times: list[float], figures: dict[str, Any]) -> None:
    times.sort()
    figures[f"{name}_ms_median"] = round(statistics.median(times) * 1000, 3)
    figures[f"{name}_ms_p99"] = round(times[int(0.99 * (len(times) - 1))] * 1000, 3)


def bench_round_trip(procs: Procs, calls: int, figures: dict[str, Any]) -> None:
    config = sims(procs, 1e-6)["robot1"]

    async def measure() -> dict[str, list[float]]:
        backend = Ros2Backend("robot1", config)
        await backend.setup()
        times: dict[str, list[float]] = {"goal": [], "service": []}
        for kind, call in (("goal", SkillCall(skill=Skill.NAVIGATION, argument="entrance")),
                           ("service", SkillCall(skill=Skill.OBJECT_DETECTION, argument="apple"))):
            for _ in range(calls):
                began = time.perf_counter()
                await backend.execute(call)
                times[kind].append(time.perf_counter() - began)
        return times

    for kind, rt in asyncio.run(measure()).items():
        percentiles(f"{kind}_round_trip", rt, figures)
        print(f"{kind} round trip over DDS ({calls} calls): median "
              f"{figures[f'{kind}_round_trip_ms_median']} ms, p99 {figures[f'{kind}_round_trip_ms_p99']} ms")
    found, starts = [], []
    for _ in range(5):
        out = subprocess.run([sys.executable, "-c", PROBE, "/robot1/navigate_to_pose"],
                             capture_output=True, text=True, timeout=60, check=True)
        took, start = (float(x) for x in out.stdout.split())
        found.append(took)
        starts.append(start)
    figures["discovery_s_median"] = round(statistics.median(found), 3)
    figures["discovery_s_max"] = round(max(found), 3)
    figures["node_start_s_median"] = round(statistics.median(starts), 3)
    print(f"discovery, a new process's node to its NavigateToPose server (5 processes): median "
          f"{figures['discovery_s_median']} s, max {figures['discovery_s_max']} s (the node itself: "
          f"{figures['node_start_s_median']} s)")


def serve(procs: Procs, configs: dict[str, Path], knowledge: str) -> Fleet:
    """Both robots' ``robot serve --backend ros2`` (robot1 the fleet's hub)."""
    endpoint, fleet = free_endpoint(), f"ros2bench{os.getpid()}"
    files = own_files(procs.folder, knowledge)
    for robot in ROBOTS:
        hub = "--listen" if robot == ROBOTS[0] else "--connect"
        procs.onsite(robot, "robot", "serve", "--robot", robot, "--scenario", "paper_house",
                     "--fleet-name", fleet, hub, endpoint, "--knowledge", str(files[robot]),
                     "--backend", "ros2", "--ros-config", str(configs[robot]))
    return Fleet(endpoints=Endpoints(connect=(endpoint,)), name=fleet, wait=list(ROBOTS), wait_timeout=60)


def bench_demo(folder: Path, planner: str, knowledge: str, scales: list[float],
               figures: dict[str, Any]) -> None:
    sc = load_scenario("paper_house")
    sim = run_simulated(DEMO, sc, resolve_knowledge(knowledge, sc), make_planner(planner))
    figures["sim_makespan_s"] = sim.makespan
    for scale in scales:
        procs = Procs(folder)
        try:
            options = serve(procs, sims(procs, scale), knowledge)
            asyncio.run(robots_live(options))
            wall, result, _ = timed_run(planner, options)
        finally:
            procs.end()
        demo_ratio(figures, scale, wall, result.delivered, sim, "simulated ROS 2 robots")


def ros1_figures(args: argparse.Namespace) -> dict[str, Any] | None:
    """``benchmarks/ros.py``'s figures with the same settings, in a process of its own (ROS 1's
    and ROS 2's message packages share names); None without ROS 1."""
    if shutil.which("roscore") is None:
        print("ROS 1 figures: no roscore here")
        return None
    out = subprocess.run([sys.executable, str(HERE / "ros.py"), "--calls", str(args.calls), "--scales",
                          args.scales, "--planner", args.planner, "--knowledge", args.knowledge],
                         capture_output=True, text=True, timeout=1800)
    if out.returncode != 0:
        print(f"ROS 1 figures: benchmarks/ros.py exited {out.returncode}:", *out.stdout.splitlines(),
              (out.stderr.strip().splitlines() or [""])[-1], sep="\n  ")
        return None
    print("ROS 1, the same figures:", *out.stdout.splitlines()[:-1], sep="\n  ")
    figures: dict[str, Any] = json.loads(out.stdout.splitlines()[-1])["figures"]
    return figures


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=200)
    parser.add_argument("--scales", default="0.2,0.05")
    parser.add_argument("--planner", default="grounded")
    parser.add_argument("--knowledge", default="paper_tables")
    parser.add_argument("--no-ros1", action="store_true", help="leave out ROS 1's figures")
    args = parser.parse_args()
    domain = 150 + os.getpid() % 50
    os.environ.pop("ROS_LOCALHOST_ONLY", None)
    os.environ.update(ROS_DOMAIN_ID=str(domain), ROS_AUTOMATIC_DISCOVERY_RANGE="LOCALHOST")
    figures: dict[str, Any] = {}
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        procs = Procs(folder)
        try:
            bench_round_trip(procs, args.calls, figures)
        finally:
            procs.end()
        bench_demo(folder, args.planner, args.knowledge, [float(x) for x in args.scales.split(",")],
                   figures)
    if not args.no_ros1:
        figures["ros1"] = ros1_figures(args)
    config = {"seed": 0, "scenario": "paper_house", "knowledge": args.knowledge,
              "planner": args.planner, "model": None, "instruction": DEMO, "ros_domain_id": domain,
              "transport": "ROS 2 Kilted rclpy over Fast DDS, loopback (ROS_AUTOMATIC_DISCOVERY_RANGE="
              "LOCALHOST, onsite's profile), Zenoh tcp loopback (coordinator -> robot process)",
              "cpus": os.cpu_count(), "load_average": os.getloadavg()[0]}
    print(json.dumps({"config": config, "figures": figures}))


if __name__ == "__main__":
    main()
