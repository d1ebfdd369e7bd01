"""Benchmark of learning one robot's long teaching log: how the time grows with its sessions.

For each size, a generated teaching log (``synthetic.teaching_home``: sentences heard in a
home, as ``onsite learn --observations`` reads them) is written as JSONL, read back with
``read_observations`` and learned with ``learn`` (the ``onsite learn`` path). Prints, per
size, the seconds spent reading, in the online pass (the particle filter) and refining (the
sweeps and moves over the whole log), the total, sessions per second, and the load average;
ends with one JSON line of all figures. The machine may be shared: read the load average.

    python benchmarks/learning_scale.py [--sizes 10000 30000] [--seed N]
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import tempfile
import time
from pathlib import Path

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

    start = time.perf_counter()
    learn("robot", read, seed=seed, progress=tick)
    end = time.perf_counter()
    online = online_done[0] - start
    return {"sessions": sessions, "read_s": round(read_s, 2), "online_s": round(online, 1),
            "refine_s": round(end - online_done[0], 1), "total_s": round(read_s + end - start, 1),
            "sessions_per_s": round(sessions / (read_s + end - start), 1),
            "load_average": round(os.getloadavg()[0], 2)}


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
              f"{row['refine_s']} s, total {row['total_s']} s ({row['sessions_per_s']} sessions/s, "
              f"load {row['load_average']})", flush=True)
    print(json.dumps({"benchmark": "learning_scale", "seed": args.seed, "cpus": os.cpu_count(),
                      "python": platform.python_version(), "limit": MAX_SESSIONS, "rows": rows}))


if __name__ == "__main__":
    main()
