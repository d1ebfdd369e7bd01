"""The optimal planner against the default and the oracle, over seeds, with and without failures.

    python benchmarks/optimal_planner.py [--planners grounded,optimal] [--seeds 0,1,2]
        [--failure-rates 0,0.3] [--tasks 5] [--scenarios shared_floor_home,paper_house,...]
        [--model local] [--records FILE]

For every seed and failure rate, ``onsite bench fleet``'s tasks (``--tasks`` per scenario) are run
by every planner and the oracle. Per failure rate and planner: the observed makespan over the
oracle's (the mean over the tasks both completed, per seed, and the mean of those), the tasks
completed, the tasks on
which another planner of the run did better ("beaten": it delivered everything with a lower
makespan, or where this one did not), and the mean and largest planning time. Ends with one JSON
line: the figures, seeds, scenarios, knowledge and configuration. ``--records`` writes every
run's record (seed, failure rate, scenario, task, planner, makespan, ...), one JSON line each.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import time
from typing import Any

from onsite.bench.fleet import FleetRecord, fleet_worlds, run_fleet, summarize_fleet

SCENARIOS = "shared_floor_home,paper_house,generated:8,generated:16"


def run(seed: int, rate: float, args: argparse.Namespace, model: Any) -> list[FleetRecord]:
    worlds = fleet_worlds(args.scenarios, args.knowledge, seed, rate)
    return run_fleet(worlds, args.planners.split(","), args.tasks, seed, model=model)


def figures(by_seed: dict[int, list[FleetRecord]]) -> dict[str, dict[str, Any]]:
    """Per planner over every seed: ratio to the oracle, completed, beaten, planning seconds."""
    records = [r for rs in by_seed.values() for r in rs]
    out: dict[str, dict[str, Any]] = {}
    for planner in dict.fromkeys(r.planner for r in records):
        per_seed = {seed: _overall(rs, planner) for seed, rs in by_seed.items()}
        mine = [r for r in records if r.planner == planner]
        ratios = [s["makespan_vs_oracle"][0] for s in per_seed.values() if s["makespan_vs_oracle"]]
        out[planner] = {
            "tasks": len(mine), "completed": sum(r.success for r in mine),
            "beaten": sum(int(s["beaten"]) for s in per_seed.values()),
            "makespan_vs_oracle": round(statistics.mean(ratios), 4) if ratios else None,
            "per_seed": {seed: (round(s["makespan_vs_oracle"][0], 4) if s["makespan_vs_oracle"]
                                else None) for seed, s in per_seed.items()},
            "planning_s": round(statistics.mean(r.planning_seconds for r in mine), 3),
            "planning_s_max": round(max(r.planning_seconds for r in mine), 3),
        }
    return out


def _overall(records: list[FleetRecord], planner: str) -> dict[str, Any]:
    """The planner's summary row over every scenario of one seed."""
    summary = summarize_fleet(records)
    key = f"all/{planner}"
    return summary[key] if key in summary else next(
        s for s in summary.values() if s["planner"] == planner)


def main() -> None:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--planners", default="grounded,optimal")
    parser.add_argument("--seeds", default="0,1,2")
    parser.add_argument("--failure-rates", default="0,0.3")
    parser.add_argument("--tasks", type=int, default=5)
    parser.add_argument("--scenarios", default=SCENARIOS)
    parser.add_argument("--knowledge", default="learned")
    parser.add_argument("--model", default=None, help="for planners that need one (hybrid)")
    parser.add_argument("--records", default=None, help="write every run's record here (JSON lines)")
    args = parser.parse_args()
    model = None
    if args.model is not None:
        from onsite.language import make_model

        model = make_model(args.model)
    seeds = [int(s) for s in args.seeds.split(",")]
    started, results = time.perf_counter(), {}
    print(f"{'failures':>8} {'planner':10} {'÷ oracle':>9} {'per seed':>24} {'done':>9} "
          f"{'beaten':>6} {'plan s':>7} {'max s':>6}")
    records = open(args.records, "w") if args.records else None  # noqa: SIM115
    for rate in (float(x) for x in args.failure_rates.split(",")):
        by_seed = {seed: run(seed, rate, args, model) for seed in seeds}
        if records is not None:
            for seed, rs in by_seed.items():
                records.writelines(json.dumps({"seed": seed, "failure_rate": rate,
                                               **r.model_dump()}) + "\n" for r in rs)
        table = figures(by_seed)
        results[str(rate)] = table
        for planner, f in table.items():
            ratio = "-" if f["makespan_vs_oracle"] is None else f"{f['makespan_vs_oracle']:.3f}"
            seeds_txt = " ".join("-" if v is None else f"{v:.3f}" for v in f["per_seed"].values())
            print(f"{rate:>8g} {planner:10} {ratio:>9} {seeds_txt:>24} "
                  f"{f['completed']:>4}/{f['tasks']:<4} {f['beaten']:>6} {f['planning_s']:>7.2f} "
                  f"{f['planning_s_max']:>6.2f}", flush=True)
    if records is not None:
        records.close()
    print(json.dumps({"benchmark": "optimal_planner", "seeds": seeds, "scenarios": args.scenarios,
                      "knowledge": args.knowledge, "tasks_per_scenario": args.tasks,
                      "planners": args.planners, "model": args.model,
                      "load": os.getloadavg()[0], "wall_s": round(time.perf_counter() - started, 1),
                      "results": results}))


if __name__ == "__main__":
    main()
