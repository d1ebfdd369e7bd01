"""The household service's costs: submit-to-plan latency, throughput, the gain from running a
queue concurrently, memory.

    python benchmarks/serve.py [--tasks 20] [--clients 4] [--time-scale 0.01] [--planner grounded]
                               [--load 200] [--load-clients 10] [--kill-after 3]

Starts `onsite serve` (its own simulated fleet of the paper house, paper_tables knowledge, on
127.0.0.1, in a temporary folder), then:

1. The queue: ``--tasks`` tasks (each one object, alternating between the robots' floors so both
   robots have work) submitted at once by ``--clients`` concurrent HTTP clients. Submit-to-plan
   latency (the service's own timestamps, planned - submitted) p50 and p99; submit-to-end p50
   and p99; throughput (tasks ended per minute of wall time); the queue's makespan (first
   submitted to last finished).
2. One at a time: the world reset, the same tasks submitted one after another, each waited
   for; the sum of their makespans (submitted to finished) against the queue's makespan (the
   gain from concurrency).
3. The service's resident memory (VmRSS) after start and after the queue.
4. Load and a crash: the world reset, ``--load`` tasks (objects in turn, so most ask for one
   already asked for and are refused, saying why) from ``--load-clients`` clients; the service
   SIGKILLed ``--kill-after`` seconds into the load and started again (``--kill-after 0``: not
   killed). Every task must end, none lost or listed twice, and the world's calls begun and
   applied must equal the tasks' steps (none run twice); the service's memory after the load.
Ends with one JSON line: figures, seed, scenario, knowledge, planner and configuration.
"""

from __future__ import annotations

import argparse
import json
import os
import signal
import socket
import subprocess
import sys
import tempfile
import time
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path
from typing import Any

from onsite.errors import OnsiteError
from onsite.knowledge_sets import paper_tables
from onsite.service.client import Client

ENDED = ("succeeded", "partly", "failed", "cancelled", "refused")


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def objects(n: int, repeat: bool = False) -> list[str]:
    """``n`` objects, alternating between robot1's floor and robot2's (each at most once, unless
    ``repeat``: then in turn again)."""
    tables = paper_tables()
    floors = [sorted(o for o, k in tables[r].objects.items() if k.marginal > 0.5) for r in sorted(tables)]
    mixed = [o for pair in zip(*floors, strict=False) for o in pair]
    if n > len(mixed) and not repeat:
        raise SystemExit(f"--tasks: at most {len(mixed)} (one object each, none asked twice)")
    return [mixed[i % len(mixed)] for i in range(n)]


def asking(names: list[str]) -> list[str]:
    return [f"Could you please find the {o.replace('_', ' ')}?" for o in names]


class Service:
    """`onsite serve` in a temporary folder, started and SIGKILLed or stopped at will."""

    def __init__(self, args: argparse.Namespace) -> None:
        self.folder = Path(tempfile.mkdtemp(prefix="onsite-serve-bench-"))
        self.env = {**os.environ, "ONSITE_CACHE_DIR": str(self.folder / "cache"), "ONSITE_EMBEDDED": "off"}
        self.port, self.fleet = free_port(), "bench"
        self.argv = [sys.executable, "-m", "onsite", "serve", "--planner", args.planner, "--model",
                     "scripted", "--knowledge", "paper_tables", "--time-scale", str(args.time_scale),
                     "--port", str(self.port), "--data", str(self.folder / "data"),
                     "--fleet-name", self.fleet]
        self.proc: subprocess.Popen[bytes] | None = None

    def start(self) -> float:
        """Start it; the seconds until it answers."""
        started = time.monotonic()
        self.proc = subprocess.Popen(self.argv, env=self.env, stdout=subprocess.DEVNULL,
                                     stderr=subprocess.DEVNULL)
        while True:
            try:
                Client(self.url, "").call("GET", "/v1/health")
                return round(time.monotonic() - started, 2)
            except OnsiteError:
                if self.proc.poll() is not None or time.monotonic() - started > 180:
                    raise SystemExit("onsite serve did not start") from None
                time.sleep(0.1)

    @property
    def url(self) -> str:
        return f"http://127.0.0.1:{self.port}"

    def client(self) -> Client:
        return Client(self.url, (self.folder / "data" / "token").read_text().strip())

    def reset(self) -> None:
        subprocess.run([sys.executable, "-m", "onsite", "fleet", "reset", "--fleet-name", self.fleet],
                       env=self.env, check=True, capture_output=True)

    def kill(self) -> None:
        assert self.proc is not None
        self.proc.send_signal(signal.SIGKILL)
        self.proc.wait(timeout=30)

    def stop(self) -> None:
        if self.proc is not None and self.proc.poll() is None:
            self.proc.send_signal(signal.SIGTERM)
            self.proc.wait(timeout=60)


def rss_mb(pid: int) -> float:
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmRSS:"):
            return int(line.split()[1]) / 1024
    return 0.0


def wait_ended(client: Client, ids: list[int], timeout: float = 600.0) -> list[dict[str, Any]]:
    until = time.monotonic() + timeout
    while True:
        tasks = {t["id"]: t for t in client.call("GET", "/v1/tasks?limit=10000")}
        if all(tasks[i]["state"] in ENDED for i in ids):
            return [tasks[i] for i in ids]
        if time.monotonic() > until:
            raise SystemExit(f"tasks not ended within {timeout} s")
        time.sleep(0.05)


def pct(values: list[float], q: float) -> float:
    ordered = sorted(values)
    return round(ordered[min(len(ordered) - 1, int(q * len(ordered)))], 3)


def queue(client: Client, instructions: list[str], clients: int) -> dict[str, Any]:
    """Every task submitted at once by ``clients`` threads, then waited for."""
    with ThreadPoolExecutor(clients) as pool:
        ids = list(pool.map(lambda text: client.call("POST", "/v1/tasks", {"instruction": text})["id"],
                            instructions))
    tasks = wait_ended(client, ids)
    first, last = min(t["submitted"] for t in tasks), max(t["finished"] for t in tasks)
    planned = [t["planned"] - t["submitted"] for t in tasks if t["planned"]]
    ended = [t["finished"] - t["submitted"] for t in tasks]
    states = {s: sum(t["state"] == s for t in tasks) for s in ENDED}
    return {"tasks": len(tasks), "states": {s: n for s, n in states.items() if n},
            "ids_unique": len(set(ids)) == len(ids),
            "submit_to_plan_p50_s": pct(planned, 0.5), "submit_to_plan_p99_s": pct(planned, 0.99),
            "submit_to_end_p50_s": pct(ended, 0.5), "submit_to_end_p99_s": pct(ended, 0.99),
            "makespan_s": round(last - first, 3),
            "throughput_per_min": round(len(tasks) / (last - first) * 60, 1)}


def one_at_a_time(client: Client, instructions: list[str]) -> float:
    total = 0.0
    for text in instructions:
        task_id = client.call("POST", "/v1/tasks", {"instruction": text})["id"]
        (task,) = wait_ended(client, [task_id])
        total += task["finished"] - task["submitted"]
    return round(total, 3)


def load(service: Service, n: int, clients: int, kill_after: float) -> dict[str, Any]:
    """``n`` tasks from ``clients`` clients, the service SIGKILLed and restarted mid-load."""
    service.reset()
    client = service.client()
    world = client.call("GET", "/v1/world")
    before = sum(world["calls"].values()), sum(world["applied"].values())
    known = {t["id"] for t in client.call("GET", "/v1/tasks?limit=10000")}
    started = time.monotonic()
    with ThreadPoolExecutor(clients) as pool:
        ids = list(pool.map(lambda text: client.call("POST", "/v1/tasks", {"instruction": text})["id"],
                            asking(objects(n, repeat=True))))
    killed = kill_after > 0
    if killed:
        time.sleep(max(kill_after - (time.monotonic() - started), 0.0))
        service.kill()
        service.start()
        client = service.client()
    tasks = wait_ended(client, ids)
    listed = [t["id"] for t in client.call("GET", "/v1/tasks?limit=10000") if t["id"] not in known]
    full = [client.call("GET", f"/v1/tasks/{i}") for i in ids]
    steps = sum(len(r["steps"]) for t in full if t["result"] for r in t["result"]["robots"].values())
    world = client.call("GET", "/v1/world")
    calls, applied = sum(world["calls"].values()) - before[0], sum(world["applied"].values()) - before[1]
    states = {s: sum(t["state"] == s for t in tasks) for s in ENDED}
    assert service.proc is not None
    return {"tasks": n, "clients": clients, "killed_after_s": kill_after if killed else None,
            "states": {s: k for s, k in states.items() if k}, "all_ended": len(tasks) == n,
            "listed_once": sorted(listed) == sorted(ids) and len(set(ids)) == n,
            "every_end_has_a_reason": all(t["reason"] for t in tasks),
            "world_calls": calls, "world_applied": applied, "steps": steps,
            "exactly_once": calls == applied == steps,
            "seconds": round(time.monotonic() - started, 1),
            "rss_mb_after": round(rss_mb(service.proc.pid), 1)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", type=int, default=20)
    parser.add_argument("--clients", type=int, default=4)
    parser.add_argument("--time-scale", type=float, default=0.01)
    parser.add_argument("--planner", default="grounded")
    parser.add_argument("--load", type=int, default=200)
    parser.add_argument("--load-clients", type=int, default=10)
    parser.add_argument("--kill-after", type=float, default=3.0)
    args = parser.parse_args()
    instructions = asking(objects(args.tasks))
    service = Service(args)
    try:
        start_s = service.start()
        client = service.client()
        assert service.proc is not None
        rss_start = rss_mb(service.proc.pid)
        concurrent = queue(client, instructions, args.clients)
        rss_after = rss_mb(service.proc.pid)
        service.reset()
        alone = one_at_a_time(client, instructions)
        loaded = load(service, args.load, args.load_clients, args.kill_after) if args.load else None
    finally:
        service.stop()
    figures = {"start_s": start_s, "queue": concurrent, "one_at_a_time_sum_s": alone,
               "concurrency_gain": round(alone / concurrent["makespan_s"], 2),
               "rss_mb_start": round(rss_start, 1), "rss_mb_after_queue": round(rss_after, 1),
               "load": loaded}
    print(f"start {start_s} s; {args.tasks} tasks from {args.clients} clients at time scale "
          f"{args.time_scale}: {concurrent['states']}")
    print(f"submit-to-plan p50 {concurrent['submit_to_plan_p50_s']} s, p99 "
          f"{concurrent['submit_to_plan_p99_s']} s; submit-to-end p50 {concurrent['submit_to_end_p50_s']} s,"
          f" p99 {concurrent['submit_to_end_p99_s']} s")
    print(f"queue makespan {concurrent['makespan_s']} s ({concurrent['throughput_per_min']} tasks/min) "
          f"against {alone} s one at a time: x{figures['concurrency_gain']}")
    print(f"memory: {figures['rss_mb_start']} MB after start, {figures['rss_mb_after_queue']} MB after "
          "the queue")
    if loaded:
        print(f"load: {loaded['tasks']} tasks from {loaded['clients']} clients, killed after "
              f"{loaded['killed_after_s']} s and restarted: {loaded['states']} in {loaded['seconds']} s; "
              f"all ended {loaded['all_ended']}, listed once {loaded['listed_once']}, exactly once "
              f"{loaded['exactly_once']} ({loaded['world_calls']} calls begun, {loaded['world_applied']} "
              f"applied, {loaded['steps']} steps); memory {loaded['rss_mb_after']} MB")
    config = {"tasks": args.tasks, "clients": args.clients, "time_scale": args.time_scale,
              "planner": args.planner, "load": args.load, "load_clients": args.load_clients,
              "kill_after": args.kill_after, "scenario": "paper_house", "knowledge": "paper_tables",
              "seed": 0, "cpus": os.cpu_count()}
    print(json.dumps({"figures": figures, "config": config}))


if __name__ == "__main__":
    main()
