"""Benchmark of learning one robot's long teaching log: how the time grows with its sessions.

For each size, a generated teaching log (``synthetic.teaching_home``: sentences heard in a
home, as ``onsite learn --observations`` reads them) is written as JSONL, read back with
``read_observations`` and learned with ``learn`` (the ``onsite learn`` path, the logs'
settings ``SpatialConceptConfig.for_logs()`` adapted to the log). Prints, per size, the
seconds spent reading, in the online pass (the particle filter) and refining (the sweeps and
moves over the whole log), the total in wall and CPU time, sessions per second, and the load
average; then, for each larger size over the one before, the marginal rate (the sessions it
adds over the seconds they add) and the per-step ratio (seconds per session at the larger
size over the smaller: 1 when a step costs the same at any length), in CPU and wall time.
Ends with one JSON line of all figures, the seed, the data and the settings. The machine may
be shared: read the load average, and prefer the CPU-time figures.

    python benchmarks/learning_scale.py [--sizes 10000 30000] [--seed N]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import tempfile
import time
from itertools import pairwise
from pathlib import Path
from typing import Any

from onsite.spatial_concepts import learn, read_observations, synthetic, write_observations
from onsite.spatial_concepts.observations import MAX_SESSIONS


def timed_learning(sessions: int, seed: int) -> dict[str, float | int]:
    """Seconds to read and learn a generated log of ``sessions`` sessions, by stage."""
    log, _ = synthetic.teaching_home(seed, sessions=sessions)
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "log.jsonl"
        write_observations(log, path)
        start = time.perf_counter()
        read = read_observations(path)
    read_s = time.perf_counter() - start
    online_done: list[float] = []

    def tick(done: int, total: int) -> None:
        if done == total:
            online_done.append(time.perf_counter())

    start, cpu = time.perf_counter(), time.process_time()
    learned = learn("robot", read, seed=seed, progress=tick)
    end, cpu = time.perf_counter(), time.process_time() - cpu
    online = online_done[0] - start
    return {"sessions": sessions, "read_s": round(read_s, 2), "online_s": round(online, 1),
            "refine_s": round(end - online_done[0], 1), "total_s": round(read_s + end - start, 1),
            "learn_wall_s": round(end - start, 2), "learn_cpu_s": round(cpu, 2),
            "sessions_per_s": round(sessions / (read_s + end - start), 1),
            "load_average": round(os.getloadavg()[0], 2),
            "config": learned.knowledge.source["config"]}


def marginal(small: dict[str, Any], large: dict[str, Any]) -> dict[str, float]:
    """What the larger log adds over the smaller: sessions per second of the added time, and
    seconds per session at the larger size over the smaller (1: flat per step)."""
    out: dict[str, float] = {"from": small["sessions"], "to": large["sessions"]}
    added = large["sessions"] - small["sessions"]
    for clock in ("cpu", "wall"):
        a, b = small[f"learn_{clock}_s"], large[f"learn_{clock}_s"]
        out[f"marginal_{clock}_per_s"] = round(added / (b - a), 1) if b > a else float("inf")
        out[f"step_ratio_{clock}"] = round((b / large["sessions"]) / (a / small["sessions"]), 3)
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[10_000, MAX_SESSIONS],
                        help="sessions per log (default: 10,000 and the limit)")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    rows = []
    for size in args.sizes:
        row = timed_learning(size, args.seed)
        rows.append(row)
        print(f"{size:,} sessions: read {row['read_s']} s, online {row['online_s']} s, refine "
              f"{row['refine_s']} s, total {row['total_s']} s, learning {row['learn_cpu_s']} s "
              f"CPU ({row['sessions_per_s']} sessions/s, load {row['load_average']})", flush=True)
    steps = [marginal(a, b) for a, b in pairwise(rows)]
    for m in steps:
        print(f"{m['to']:,} over {m['from']:,} sessions: marginal {m['marginal_cpu_per_s']} "
              f"sessions/s CPU ({m['marginal_wall_per_s']} wall), per-step ratio "
              f"{m['step_ratio_cpu']} CPU ({m['step_ratio_wall']} wall)")
    config = rows[0].pop("config") if rows else None
    for row in rows[1:]:
        row.pop("config")
    print(json.dumps({"benchmark": "learning_scale", "seed": args.seed, "cpus": os.cpu_count(),
                      "data": "synthetic.teaching_home(seed, sessions=size)",
                      "config": config, "python": platform.python_version(),
                      "limit": MAX_SESSIONS, "rows": rows, "marginal": steps}))


if __name__ == "__main__":
    main()
