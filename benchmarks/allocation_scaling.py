"""Scaling of the allocation: planning time and allocation-prompt size as the fleet grows.

    python benchmarks/allocation_scaling.py [--seed 0] [--subtasks 100] [--repeats 3]

Sites come from ``onsite.bench.fleet_sites.generate_site`` (4 rooms per robot), knowledge from
``noisy_knowledge`` (each robot has seen 80% of its zone's objects). For robots 2..32 and
``--subtasks`` subtasks: the seconds of ``allocate_optimal`` (expected costs and CP-SAT, no
language model; best of ``--repeats``) and of the paper's rule. For known objects 24..500 (8
robots, 4 subtasks): the size of the language-model allocation prompt, lean (rows of the objects
asked about, the default) and full (every known object, as in the paper), in characters and
approximate tokens (characters / 4). Prints one row per configuration, then a JSON line.
"""

from __future__ import annotations

import argparse
import json
import tempfile
import time
from pathlib import Path
from typing import Any

import yaml

from onsite.bench.fleet_oracle import noisy_knowledge
from onsite.bench.fleet_sites import generate_site
from onsite.context import PlanningContext, planning_view
from onsite.planning.allocate.grounded import allocate_grounded
from onsite.planning.allocate.optimal import allocate_optimal
from onsite.planning.types import make_subtasks
from onsite.prompts import allocate_messages
from onsite.scenario import Scenario, load_scenario

ROBOTS = [2, 4, 8, 16, 32]
KNOWN = [24, 100, 250, 500]


def _site(rooms: int, robots: int, objects: int, seed: int) -> Scenario:
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "site.yaml"
        path.write_text(yaml.safe_dump(generate_site(rooms, robots, objects, seed)))
        return load_scenario(path)


def _context(sc: Scenario, seed: int) -> PlanningContext:
    return planning_view(sc.site, noisy_knowledge(sc, seed))


def _best(fn: Any, repeats: int, *args: Any) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn(*args)
        times.append(time.perf_counter() - t0)
    return min(times)


def planning_times(seed: int, subtasks: int, repeats: int) -> list[dict[str, Any]]:
    rows = []
    for n in ROBOTS:
        sc = _site(4 * n, n, max(subtasks, 10 * n), seed)
        ctx = _context(sc, seed)
        objs = sorted(o for o in sc.objects if sc.robots_reaching(sc.objects[o].room))[:subtasks]
        sts = make_subtasks(objs)
        rows.append({"robots": n, "subtasks": len(sts),
                     "optimal_s": round(_best(allocate_optimal, repeats, sts, ctx), 4),
                     "grounded_s": round(_best(allocate_grounded, repeats, sts, ctx), 4)})
    return rows


def prompt_sizes(seed: int) -> list[dict[str, Any]]:
    rows = []
    for k in KNOWN:
        sc = _site(32, 8, k, seed)
        ctx = _context(sc, seed)
        sts = make_subtasks(sorted(sc.objects)[:4])
        lean = sum(len(m["content"]) for m in allocate_messages(sts, ctx, "lean"))
        full = sum(len(m["content"]) for m in allocate_messages(sts, ctx, "full"))
        rows.append({"known_objects": k, "subtasks": 4, "lean_chars": lean, "lean_tokens": lean // 4,
                     "full_chars": full, "full_tokens": full // 4})
    return rows


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--subtasks", type=int, default=100)
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    times = planning_times(args.seed, args.subtasks, args.repeats)
    for row in times:
        print(f"{row['robots']:>3} robots x {row['subtasks']} subtasks: optimal "
              f"{row['optimal_s']:.3f} s, grounded {row['grounded_s']:.4f} s")
    sizes = prompt_sizes(args.seed)
    for row in sizes:
        print(f"{row['known_objects']:>4} known objects, 4 subtasks: lean prompt ~{row['lean_tokens']} "
              f"tokens, full ~{row['full_tokens']} tokens")
    print(json.dumps({"seed": args.seed, "model": None, "scenario": "generated (4 rooms/robot)",
                      "knowledge": "noisy_knowledge (80% seen, 85% right)",
                      "planning": times, "prompts": sizes}))


if __name__ == "__main__":
    main()
