"""The fleet runtime's costs on loopback: call round trip, discovery, overhead, memory.

    python benchmarks/fleet.py [--sizes 2,4,8,16] [--calls 300] [--scales 0.2,0.05,0.01,0.002]
                               [--repeat 3] [--planner grounded] [--links auto|hub|direct]

1. Per skill call round trip over Zenoh (coordinator -> robot process -> world process and
   back, the skill itself taking ~0 s at time scale 1e-6): median and p99, and the CPU time
   each process (coordinator, router, world, robot) spends per call.
2. Time for a fresh coordinator to discover and query N robot processes (liveliness, then
   every robot's info and knowledge), N = 2, 4, 8, 16: median of 5.
3. The demo's wall makespan / (simulated makespan x time scale) at time scales 0.2, 0.05, 0.01
   and 0.002 (``--scales``; best of 3, the world reset before each run), the runtime's
   overhead per step: (wall - simulated x scale) / the steps of the busiest robot, and the CPU
   time per step: coordinator + robots + world (router apart) / every robot's steps.
4. Resident memory per robot process (VmRSS), mean and max.
Fleets are linked as ``fleet up --links`` would (auto: direct peer links up to 16 robots);
``--links hub`` measures every message through the router.
Ends with one JSON line: figures, seed, scenario, knowledge, planner and configuration.
"""

from __future__ import annotations

import argparse
import asyncio
import json
import os
import socket
import statistics
import tempfile
import time
from pathlib import Path
from typing import Any

import yaml

from onsite.core.skills import Skill, SkillCall
from onsite.execution.executor import Observer
from onsite.fleet.manage.launcher import FleetState, fleet_down, fleet_links, fleet_up
from onsite.fleet.run.coordinator import Fleet, arun_fleet
from onsite.fleet.run.remote import Liveliness, RemoteRobotBackend
from onsite.fleet.wire.discovery import query_robots, wait_for_robots
from onsite.fleet.wire.session import Bridge, Endpoints, Links, close_session, open_session
from onsite.knowledge import save_knowledge
from onsite.knowledge_sets import resolve_knowledge
from onsite.pipeline import RunResult, run_simulated
from onsite.planning.planners.registry import make_planner
from onsite.runs import RunHooks
from onsite.scenario import load_scenario

DEMO = "Could you please find an apple and a banana?"


def free_endpoint() -> str:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return f"tcp/127.0.0.1:{s.getsockname()[1]}"


def many_robots(n: int, folder: Path) -> tuple[Path, Path]:
    """The paper house with ``n`` robots (alternating floors) and their knowledge (copied tables)."""
    raw = yaml.safe_load((Path(__file__).parents[1] / "src/onsite/scenarios/paper_house.yaml").read_text())
    base = {r["id"]: r for r in raw["robots"]}
    raw["robots"] = [{**base[f"robot{1 + i % 2}"], "id": f"robot{i + 1}"} for i in range(n)]
    raw["name"] = f"paper_house_{n}"
    scenario = folder / f"paper_house_{n}.yaml"
    scenario.write_text(yaml.safe_dump(raw))
    tables = resolve_knowledge("paper_tables", load_scenario("paper_house"))
    ks = {f"robot{i + 1}": tables[f"robot{1 + i % 2}"].model_copy(update={"robot": f"robot{i + 1}"})
          for i in range(n)}
    save_knowledge(ks, folder / f"knowledge_{n}")
    return scenario, folder / f"knowledge_{n}"


async def round_trips(endpoint: str, fleet: str, calls: int, state: FleetState | None = None,
                      links: Links = "hub") -> tuple[list[float], dict[str, float]]:
    """Each call's round trip, and the CPU seconds the calls took per process (with ``state``)."""
    session = open_session(Endpoints(connect=(endpoint,), links=links))  # linked as the coordinator
    bridge = Bridge(session, asyncio.get_running_loop())
    try:
        liveliness = Liveliness(bridge, fleet)
        await wait_for_robots(bridge, fleet, ["robot1"])
        await asyncio.sleep(0.3)
        robot = RemoteRobotBackend(bridge, fleet, "robot1", liveliness)
        call = SkillCall(skill=Skill.OBJECT_DETECTION, argument="apple")
        await robot.execute(call)  # the first call, before the count
        before, coordinator = (fleet_cpu_s(state) if state else {}), time.process_time()
        out = []
        for _ in range(calls):
            t = time.perf_counter()
            await robot.execute(call)
            out.append(time.perf_counter() - t)
        cpu = {"coordinator": time.process_time() - coordinator}
        cpu.update({r: t - before[r] for r, t in (fleet_cpu_s(state) if state else {}).items()})
        return out, cpu
    finally:
        close_session(session)


async def discover(endpoint: str, fleet: str, n: int) -> float:
    started = time.perf_counter()
    session = open_session(Endpoints(connect=(endpoint,)))
    bridge = Bridge(session, asyncio.get_running_loop())
    try:
        ids = await wait_for_robots(bridge, fleet, n, timeout=120)
        await query_robots(bridge, fleet, ids)
        return time.perf_counter() - started
    finally:
        close_session(session)


def rss_mb(state: FleetState) -> list[float]:
    out = []
    for p in state.processes:
        if p.role != "world" and not p.role.startswith("router"):
            for line in Path(f"/proc/{p.pid}/status").read_text().splitlines():
                if line.startswith("VmRSS:"):
                    out.append(int(line.split()[1]) / 1024)
    return out


LINKS = "auto"
"""``--links``: how the benchmark's fleets link their processes (``fleet up --links``)."""


def up(name: str, scenario: str, robots: list[str], extra: list[str]) -> FleetState:
    endpoint = free_endpoint()
    return fleet_up(scenario, robots, name, endpoint, ["--seed", "0"], extra, timeout=300,
                    links=fleet_links(LINKS, endpoint, False, len(robots)))


def bench_sizes(sizes: list[int], folder: Path, figures: dict[str, Any]) -> None:
    for n in sizes:
        scenario, knowledge = many_robots(n, folder)
        state = up(f"bench{n}", str(scenario), [f"robot{i + 1}" for i in range(n)],
                   ["--time-scale", "1e-6", "--knowledge", str(knowledge)])
        try:
            times = [asyncio.run(discover(state.endpoint, state.fleet, n)) for _ in range(5)]
            figures[f"discover_query_s_{n}"] = round(statistics.median(times), 4)
            mem = rss_mb(state)
            figures[f"rss_mb_mean_{n}"] = round(statistics.mean(mem), 1)
            figures[f"rss_mb_max_{n}"] = round(max(mem), 1)
            print(f"N={n:2d}: discover+query {times and statistics.median(times) * 1000:.1f} ms (median "
                  f"of 5); robot process RSS mean {statistics.mean(mem):.1f} MB, max {max(mem):.1f} MB")
        finally:
            fleet_down(state.fleet)


def bench_round_trip(calls: int, figures: dict[str, Any]) -> None:
    state = up("benchrt", "paper_house", ["robot1"], ["--time-scale", "1e-6", "--knowledge", "paper_tables"])
    try:
        times, cpu = asyncio.run(round_trips(state.endpoint, state.fleet, calls, state, state.links))
    finally:
        fleet_down(state.fleet)
    rt = sorted(times)
    per_call = {role: round(t / calls * 1000, 3) for role, t in cpu.items()}
    figures["round_trip_ms_median"] = round(statistics.median(rt) * 1000, 3)
    figures["round_trip_ms_p99"] = round(rt[int(0.99 * (len(rt) - 1))] * 1000, 3)
    figures["round_trip_cpu_ms_per_call"] = per_call
    print(f"skill call round trip ({calls} calls, via the world process): median "
          f"{figures['round_trip_ms_median']} ms, p99 {figures['round_trip_ms_p99']} ms; CPU per "
          f"call {sum(per_call.values()):.2f} ms ({', '.join(f'{r} {t}' for r, t in per_call.items())})")


def fleet_cpu_s(state: FleetState) -> dict[str, float]:
    """CPU seconds (user + system) used so far by each process of the fleet, by role."""
    tick = os.sysconf("SC_CLK_TCK")
    out = {}
    for p in state.processes:
        fields = Path(f"/proc/{p.pid}/stat").read_text().rsplit(")", 1)[1].split()
        out[p.role] = (int(fields[11]) + int(fields[12])) / tick
    return out


def timed_run(planner: str, options: Fleet,
              state: FleetState | None = None) -> tuple[float, RunResult, dict[str, float]]:
    """One demo run, its wall makespan to the microsecond (the trace rounds to 10 ms): from
    the plan made to the last step observed, and the CPU seconds it took per process (the
    coordinator is this process; its share includes planning, discovery and the report; the
    fleet's processes when its ``state`` is given)."""
    marks: list[float] = []
    before, coordinator = fleet_cpu_s(state) if state else {}, time.process_time()

    def watch(robots: object) -> Observer:
        return lambda robot, event: marks.append(time.perf_counter())

    hooks = RunHooks(robots=watch, plan=lambda plan: marks.append(time.perf_counter()))
    result = asyncio.run(arun_fleet(DEMO, make_planner(planner), options, hooks=hooks))
    cpu = {"coordinator": time.process_time() - coordinator}
    if state is not None:
        cpu.update({r: t - before[r] for r, t in fleet_cpu_s(state).items()})
    return marks[-1] - marks[0], result, cpu


def bench_overhead(planner: str, knowledge: str, scales: list[float], repeat: int,
                   figures: dict[str, Any]) -> None:
    sc = load_scenario("paper_house")
    sim = run_simulated(DEMO, sc, resolve_knowledge(knowledge, sc), make_planner(planner))
    chain = max(len(t.steps) for t in sim.robots.values())
    steps = sum(len(t.steps) for t in sim.robots.values())
    figures.update(sim_makespan_s=sim.makespan, steps_busiest_robot=chain, steps_total=steps)
    for scale in scales:
        state = up(f"benchdemo{len(figures)}", "paper_house", list(sc.robots),
                   ["--time-scale", f"{scale:g}", "--knowledge", knowledge])
        try:
            options = Fleet(endpoints=Endpoints(connect=(state.endpoint,), links=state.links),
                            name=state.fleet, wait=2, fresh=True)
            runs = [timed_run(planner, options, state) for _ in range(repeat)]
        finally:
            fleet_down(state.fleet)
        wall = min(w for w, _, _ in runs)
        ideal = sim.makespan * scale
        ratio = wall / ideal
        per_step = (wall - ideal) / chain * 1000
        same = all(r.delivered == sim.delivered for _, r, _ in runs)
        cpu = {role: statistics.mean(c[role] for _, _, c in runs) for role in runs[0][2]}  # 10 ms ticks
        fleet_cpu = sum(t for role, t in cpu.items() if not role.startswith("router"))
        figures[f"ratio_{scale:g}"] = round(ratio, 4)
        figures[f"overhead_ms_per_step_{scale:g}"] = round(per_step, 3)
        figures[f"cpu_ms_per_step_{scale:g}"] = round(fleet_cpu / steps * 1000, 3)
        figures[f"cpu_ms_per_step_router_{scale:g}"] = round(
            (sum(cpu.values()) - fleet_cpu) / steps * 1000, 3)
        figures[f"same_delivered_{scale:g}"] = same
        print(f"demo at time scale {scale:g}: simulated {sim.makespan:.1f} s x {scale:g} = {ideal:.3f} s; "
              f"wall {wall:.3f} s (best of {repeat}); ratio {ratio:.3f}; {per_step:.2f} ms per step "
              f"(wall - simulated x scale, / {chain} steps of the busiest robot); CPU "
              f"{fleet_cpu / steps * 1000:.2f} ms per step (coordinator + robots + world, / {steps} "
              f"steps; router {(sum(cpu.values()) - fleet_cpu) / steps * 1000:.2f} ms more); same "
              f"objects delivered: {same}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", default="2,4,8,16")
    parser.add_argument("--calls", type=int, default=300)
    parser.add_argument("--scales", default="0.2,0.05,0.01,0.002")
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--only", choices=["round-trip", "overhead", "sizes"], default=None)
    parser.add_argument("--planner", default="grounded")
    parser.add_argument("--knowledge", default="paper_tables")
    parser.add_argument("--links", choices=["auto", "hub", "direct"], default="auto",
                        help="fleet up --links: through the router, or direct peer links")
    args = parser.parse_args()
    figures: dict[str, Any] = {}
    global LINKS
    LINKS = args.links
    if args.only in (None, "round-trip"):
        bench_round_trip(args.calls, figures)
    if args.only in (None, "overhead"):
        bench_overhead(args.planner, args.knowledge, [float(x) for x in args.scales.split(",")],
                       args.repeat, figures)
    if args.only in (None, "sizes"):
        with tempfile.TemporaryDirectory() as tmp:
            bench_sizes([int(n) for n in args.sizes.split(",")], Path(tmp), figures)
    config = {"seed": 0, "scenario": "paper_house", "knowledge": args.knowledge, "planner": args.planner,
              "model": None, "instruction": DEMO, "transport": "zenoh tcp loopback",
              "links": f"{args.links} (direct up to 16 robots)" if args.links == "auto" else args.links,
              "cpus": os.cpu_count(), "load_average": os.getloadavg(), "repeat": args.repeat,
              "scales": args.scales}
    print(json.dumps({"config": config, "figures": figures}))


if __name__ == "__main__":
    main()


def demo_ratio(figures: dict[str, Any], scale: float, wall: float, delivered: list[str],
               sim: Any, robots: str) -> None:
    """Record and print the demo's wall makespan over the simulated one times the time scale,
    and whether the same objects were delivered (``robots`` names what ran it)."""
    ideal = sim.makespan * scale
    same = delivered == sim.delivered
    figures[f"ratio_{scale:g}"] = round(wall / ideal, 4)
    figures[f"same_delivered_{scale:g}"] = same
    print(f"demo over {robots} at time scale {scale:g}: simulated {sim.makespan:.1f} s x "
          f"{scale:g} = {ideal:.3f} s; wall {wall:.3f} s; ratio {wall / ideal:.3f}; same objects "
          f"delivered: {same}")

