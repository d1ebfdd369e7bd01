"""The ROS 1 path's costs on loopback: skill-call round trip over ROS, the demo's makespan.

    python benchmarks/ros.py [--calls 200] [--scales 0.2,0.05] [--planner grounded]

Needs Debian's ROS 1 (``roscore``); starts its own roscore on a free port.
1. Skill-call round trip over ROS (a ``ros1`` backend in this process -> a simulated ROS robot
   at time scale 1e-6 and back): a ``move_base`` goal and a ``detect`` service call, median/p99.
2. The demo's wall makespan / (simulated makespan x time scale) over two simulated ROS robots,
   each behind ``onsite robot serve --backend ros1`` on a Zenoh fleet (goal <= 1.1, as on Zenoh).
Ends with one JSON line: figures, seed, scenario, knowledge, planner and configuration.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import shutil
import signal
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
from onsite.fleet.wire.discovery import wait_for_robots
from onsite.fleet.wire.session import Bridge, Endpoints, close_session, open_session_waiting
from onsite.knowledge import save_knowledge
from onsite.knowledge_sets import resolve_knowledge
from onsite.pipeline import run_simulated
from onsite.planning.planners.registry import make_planner
from onsite.ros.backend import Ros1Backend
from onsite.ros.runtime import master_alive
from onsite.scenario import load_scenario

ROBOTS = ("robot1", "robot2")


class Procs:
    """The processes this benchmark starts, ended (SIGTERM, then SIGKILL) by ``end``."""

    def __init__(self, folder: Path):
        self.folder, self.procs = folder, []  # type: ignore[var-annotated]

    def start(self, name: str, *argv: str) -> subprocess.Popen[bytes]:
        with (self.folder / f"{name}.log").open("wb") as out:
            proc = subprocess.Popen(list(argv), stdout=out, stderr=subprocess.STDOUT)
        self.procs.append(proc)
        return proc

    def onsite(self, name: str, *args: str) -> subprocess.Popen[bytes]:
        return self.start(name, sys.executable, "-m", "onsite", *args)

    def end(self) -> None:
        for proc in reversed(self.procs):
            if proc.poll() is None:
                proc.send_signal(signal.SIGINT)
        for proc in self.procs:
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()
        self.procs.clear()


def wait_for(what: str, ready: Any, timeout: float = 60.0) -> None:
    until = time.monotonic() + timeout
    while not ready():
        if time.monotonic() > until:
            raise SystemExit(f"{what} not ready after {timeout:g} s")
        time.sleep(0.1)


def sims(procs: Procs, scale: float) -> dict[str, Path]:
    """A simulated ROS robot per robot at ``scale``; their written configs."""
    configs = {r: procs.folder / f"{r}-{scale:g}.yaml" for r in ROBOTS}
    for robot, path in configs.items():
        path.unlink(missing_ok=True)
        procs.onsite(f"sim-{robot}", "ros", "sim-robot", "--robot", robot, "--time-scale",
                     f"{scale:g}", "--write-config", str(path))
    for path in configs.values():
        wait_for(str(path), path.exists)
    return configs


def bench_round_trip(procs: Procs, calls: int, figures: dict[str, Any]) -> None:
    config = sims(procs, 1e-6)["robot1"]

    async def measure() -> dict[str, list[float]]:
        backend = Ros1Backend("robot1", config)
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
        rt.sort()
        figures[f"{kind}_round_trip_ms_median"] = round(statistics.median(rt) * 1000, 3)
        figures[f"{kind}_round_trip_ms_p99"] = round(rt[int(0.99 * (len(rt) - 1))] * 1000, 3)
        print(f"{kind} round trip over ROS ({calls} calls): median "
              f"{figures[f'{kind}_round_trip_ms_median']} ms, p99 {figures[f'{kind}_round_trip_ms_p99']} ms")


def own_files(folder: Path, knowledge: str) -> dict[str, Path]:
    """Each robot's knowledge as a file of its own: a ROS robot brings its own knowledge."""
    sc = load_scenario("paper_house")
    every = resolve_knowledge(knowledge, sc)
    return {r: save_knowledge({r: every[r]}, folder / f"{r}-knowledge")[0] for r in ROBOTS}


def serve(procs: Procs, configs: dict[str, Path], knowledge: str) -> Fleet:
    """Both robots' ``robot serve --backend ros1`` (robot1 the fleet's hub)."""
    endpoint, fleet = free_endpoint(), f"rosbench{os.getpid()}"
    files = own_files(procs.folder, knowledge)
    for robot in ROBOTS:
        hub = "--listen" if robot == ROBOTS[0] else "--connect"
        procs.onsite(robot, "robot", "serve", "--robot", robot, "--fleet-name", fleet, hub,
                     endpoint, "--knowledge", str(files[robot]), "--backend", "ros1",
                     "--ros-config", str(configs[robot]),
                     "--scenario", "paper_house")  # the paper's tables have no positions
    return Fleet(endpoints=Endpoints(connect=(endpoint,)), name=fleet, wait=list(ROBOTS),
                        wait_timeout=60)


async def robots_live(options: Fleet) -> None:
    """Wait until the hub listens and both robots are live."""
    session = await open_session_waiting(options.endpoints, timeout=60)
    try:
        await wait_for_robots(Bridge(session, asyncio.get_running_loop()), options.name,
                              list(ROBOTS), timeout=60)
    finally:
        close_session(session)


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
        demo_ratio(figures, scale, wall, result.delivered, sim, "simulated ROS robots")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--calls", type=int, default=200)
    parser.add_argument("--scales", default="0.2,0.05")
    parser.add_argument("--planner", default="grounded")
    parser.add_argument("--knowledge", default="paper_tables")
    args = parser.parse_args()
    roscore = shutil.which("roscore")
    if roscore is None:
        raise SystemExit("no roscore: apt-get install ros-core python3-rospy python3-actionlib "
                         "python3-move-base-msgs")
    figures: dict[str, Any] = {}
    with tempfile.TemporaryDirectory() as tmp:
        folder = Path(tmp)
        port = int(free_endpoint().rsplit(":", 1)[1])
        os.environ.update(ROS_MASTER_URI=f"http://127.0.0.1:{port}", ROS_IP="127.0.0.1",
                          ROS_HOSTNAME="127.0.0.1", ROS_HOME=str(folder / "ros"))
        core = Procs(folder)
        core.start("roscore", roscore, "-p", str(port))
        try:
            wait_for("roscore", lambda: master_alive(0.5))
            procs = Procs(folder)
            try:
                bench_round_trip(procs, args.calls, figures)
            finally:
                procs.end()
            bench_demo(folder, args.planner, args.knowledge,
                       [float(x) for x in args.scales.split(",")], figures)
        finally:
            core.end()
    config = {"seed": 0, "scenario": "paper_house", "knowledge": args.knowledge,
              "planner": args.planner, "model": None, "instruction": DEMO,
              "transport": "ROS 1 TCPROS loopback (robot process -> sim-robot), Zenoh tcp loopback"
              " (coordinator -> robot process)", "cpus": os.cpu_count()}
    print(json.dumps({"config": config, "figures": figures}))


if __name__ == "__main__":
    main()
