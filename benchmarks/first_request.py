"""How long the first everyday request in a home takes, in a fresh process, on the embedded model.

    python benchmarks/first_request.py [--seed S] [--threads N] [--out FILE]

Each home gets a new model (no response cache), so nothing is remembered from an earlier run
except the calibration tables shipped with onsite. For every built-in home, the first request
and a second one are timed. Then paper_house is given 1, 5 and 10 extra objects whose names
are not in the shipped tables: their forms are calibrated at the first request. Prints one line
per run and writes everything (seed, model, threads, requests) as JSON.
"""

from __future__ import annotations

import argparse
import json
import platform
import time
from pathlib import Path
from typing import Any

from onsite.context import planning_view
from onsite.knowledge_sets import resolve_knowledge
from onsite.language import LocalModel
from onsite.pipeline import plan
from onsite.planning.decompose.relevance import uncalibrated
from onsite.planning.planners.grounded import GroundedPlanner
from onsite.scenario import Scenario, builtin_scenarios, load_scenario
from onsite.site import Site

OUT = Path(__file__).resolve().parent / "results" / "first_request.json"
REQUESTS = ("Get ready for a bath.", "My throat is dry.")
# Real object names that the shipped tables do not hold (checked at run time).
NEW_OBJECTS = ["stethoscope", "metronome", "snorkel", "binoculars", "hourglass", "abacus",
               "harmonica case", "sewing machine", "tuning fork", "magnifying glass"]


def with_new_labels(site: Site, count: int) -> Site:
    """``site`` with ``count`` more object labels (known to no robot)."""
    labels = {**site.labels, **{n.replace(" ", "_"): [] for n in NEW_OBJECTS[:count]}}
    return site.model_copy(update={"labels": labels})


def timed_requests(scenario: Scenario, site: Site, seed: int, threads: int | None
                   ) -> dict[str, Any]:
    """Load a fresh model and plan two requests; the seconds of each and what was inferred."""
    model = LocalModel(cache=False, n_threads=threads)
    started = time.perf_counter()
    model.setup()
    load = time.perf_counter() - started
    ctx = planning_view(site, resolve_knowledge("learned", scenario, seed=seed))
    new_forms = len(uncalibrated(site.labels, model))
    runs = []
    for request in REQUESTS:
        planner = GroundedPlanner(seed=seed, model=model)
        calls = model.usage.calls
        started = time.perf_counter()
        decomposition, _ = plan(request, ctx, planner)
        runs.append({"request": request, "seconds": round(time.perf_counter() - started, 2),
                     "calls": model.usage.calls - calls,
                     "inferred": [s.object for s in decomposition.subtasks]})
    model.close()
    return {"load_seconds": round(load, 2), "forms_to_calibrate": new_forms, "requests": runs,
            "threads": model.n_threads, "model": model.name}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--threads", type=int, default=None)
    parser.add_argument("--out", type=Path, default=OUT)
    args = parser.parse_args()
    homes: list[dict[str, Any]] = []
    cases = [(name, 0) for name in builtin_scenarios()] + [("paper_house", n) for n in (1, 5, 10)]
    for name, extra in cases:
        scenario = load_scenario(name)
        site = with_new_labels(scenario.site, extra)
        row = {"scenario": name, "extra_labels": extra,
               **timed_requests(scenario, site, args.seed, args.threads)}
        first, second = row["requests"]
        print(f"{name} +{extra} labels: {row['forms_to_calibrate']} forms to calibrate; first"
              f" request {first['seconds']} s ({first['calls']} calls), second"
              f" {second['seconds']} s; load {row['load_seconds']} s")
        homes.append(row)
    out = {"benchmark": "first_request", "seed": args.seed, "knowledge": "learned",
           "planner": "grounded", "machine": platform.processor() or platform.machine(),
           "homes": homes}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps(out, indent=2) + "\n", encoding="utf-8")
    print(json.dumps({"written": str(args.out.name)}))


if __name__ == "__main__":
    main()
