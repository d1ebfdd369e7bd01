"""The household service's costs: submit-to-plan latency, throughput, the gain from running a
queue concurrently, memory.

    python benchmarks/serve.py [--tasks 20] [--clients 4] [--time-scale 0.01] [--planner grounded]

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


def objects(n: int) -> list[str]:
    """``n`` objects, alternating between robot1's floor and robot2's (each at most once)."""
    tables = paper_tables()
    floors = [sorted(o for o, k in tables[r].objects.items() if k.marginal > 0.5) for r in sorted(tables)]
    mixed = [o for pair in zip(*floors, strict=False) for o in pair]
    if n > len(mixed):
        raise SystemExit(f"--tasks: at most {len(mixed)} (one object each, none asked twice)")
    return mixed[:n]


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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--tasks", type=int, default=20)
    parser.add_argument("--clients", type=int, default=4)
    parser.add_argument("--time-scale", type=float, default=0.01)
    parser.add_argument("--planner", default="grounded")
    args = parser.parse_args()
    instructions = [f"Could you please find the {o.replace('_', ' ')}?" for o in objects(args.tasks)]
    folder = Path(tempfile.mkdtemp(prefix="onsite-serve-bench-"))
    env = {**os.environ, "ONSITE_CACHE_DIR": str(folder / "cache"), "ONSITE_EMBEDDED": "off"}
    port, fleet = free_port(), "bench"
    started = time.monotonic()
    proc = subprocess.Popen([sys.executable, "-m", "onsite", "serve", "--planner", args.planner,
                             "--model", "scripted", "--knowledge", "paper_tables", "--time-scale",
                             str(args.time_scale), "--port", str(port), "--data", str(folder / "data"),
                             "--fleet-name", fleet], env=env, stdout=subprocess.DEVNULL,
                            stderr=subprocess.DEVNULL)
    try:
        url = f"http://127.0.0.1:{port}"
        while True:
            try:
                Client(url, "").call("GET", "/v1/health")
                break
            except OnsiteError:
                if proc.poll() is not None or time.monotonic() - started > 180:
                    raise SystemExit("onsite serve did not start") from None
                time.sleep(0.1)
        start_s = round(time.monotonic() - started, 2)
        client = Client(url, (folder / "data" / "token").read_text().strip())
        rss_start = rss_mb(proc.pid)
        concurrent = queue(client, instructions, args.clients)
        rss_after = rss_mb(proc.pid)
        subprocess.run([sys.executable, "-m", "onsite", "fleet", "reset", "--fleet-name", fleet],
                       env=env, check=True, capture_output=True)
        alone = one_at_a_time(client, instructions)
    finally:
        proc.send_signal(signal.SIGTERM)
        proc.wait(timeout=60)
    figures = {"start_s": start_s, "queue": concurrent, "one_at_a_time_sum_s": alone,
               "concurrency_gain": round(alone / concurrent["makespan_s"], 2),
               "rss_mb_start": round(rss_start, 1), "rss_mb_after_queue": round(rss_after, 1)}
    print(f"start {start_s} s; {args.tasks} tasks from {args.clients} clients at time scale "
          f"{args.time_scale}: {concurrent['states']}")
    print(f"submit-to-plan p50 {concurrent['submit_to_plan_p50_s']} s, p99 "
          f"{concurrent['submit_to_plan_p99_s']} s; submit-to-end p50 {concurrent['submit_to_end_p50_s']} s,"
          f" p99 {concurrent['submit_to_end_p99_s']} s")
    print(f"queue makespan {concurrent['makespan_s']} s ({concurrent['throughput_per_min']} tasks/min) "
          f"against {alone} s one at a time: x{figures['concurrency_gain']}")
    print(f"memory: {figures['rss_mb_start']} MB after start, {figures['rss_mb_after_queue']} MB after "
          "the queue")
    config = {"tasks": args.tasks, "clients": args.clients, "time_scale": args.time_scale,
              "planner": args.planner, "scenario": "paper_house", "knowledge": "paper_tables", "seed": 0,
              "cpus": os.cpu_count()}
    print(json.dumps({"figures": figures, "config": config}))


if __name__ == "__main__":
    main()
