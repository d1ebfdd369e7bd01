"""Cost of each planner on the embedded model: LLM calls, tokens and seconds per instruction.

    python benchmarks/planners.py [--model local] [--knowledge learned] [--seed 0]
        [--planners grounded,hybrid,commonsense,paper] [--run-timeout 120] [--budget 900]

Runs every planner end to end (plan + simulated execution) on explicit and ambiguous
instructions with the response cache off, each run in its own process so that a run longer
than --run-timeout seconds is stopped and counted as timed out; each planner gets an equal
share of the --budget (seconds in all), explicit and ambiguous instructions alternating, and
its runs left when its share is spent are skipped. Progress goes to stderr, one line a run; then
one row per planner and kind, and a JSON line with the seed, model, scenario, knowledge,
limits and figures.
"""

from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import sys
import time
from typing import Any

INSTRUCTIONS = {
    "explicit": ["Could you please find an apple and a banana?", "I need you to locate penguin doll.",
                 "Search for the cup and the towel."],
    "ambiguous": ["Get ready for a bath", "I want to make a fruit smoothie", "Prepare breakfast."],
}
PLANNERS = ["grounded", "hybrid", "commonsense", "paper"]
SCENARIO = "paper_house"
FIGURES = ("calls", "prompt_tokens", "completion_tokens", "seconds", "success")


def measure(planner: str, instruction: str, args: dict[str, Any], out: Any) -> None:
    """One run with a fresh, uncached model (in a child process): its figures go to ``out``."""
    from onsite.knowledge_sets import resolve_knowledge
    from onsite.language import make_model
    from onsite.pipeline import run_simulated
    from onsite.planning.planners.registry import make_planner
    from onsite.scenario import load_scenario

    scenario = load_scenario(SCENARIO)
    knowledge = resolve_knowledge(args["knowledge"], scenario, seed=args["seed"])
    model = make_model(args["model"], cache=False)
    model.setup()
    started = time.perf_counter()
    r = run_simulated(instruction, scenario, knowledge,
                      make_planner(planner, seed=args["seed"], model=model), seed=args["seed"])
    out.put({"calls": r.llm["calls"], "prompt_tokens": r.llm["prompt_tokens"],
             "completion_tokens": r.llm["completion_tokens"],
             "seconds": time.perf_counter() - started, "success": float(r.success)})


def bounded(planner: str, instruction: str, args: dict[str, Any], timeout: float) -> dict[str, Any]:
    """``measure`` in a child process, stopped after ``timeout`` seconds."""
    ctx = mp.get_context("spawn")
    out = ctx.Queue()
    child = ctx.Process(target=measure, args=(planner, instruction, args, out), daemon=True)
    child.start()
    child.join(timeout)
    if child.is_alive():
        child.terminate()
        child.join()
        return {"status": "timed out"}
    if out.empty():
        return {"status": f"failed (exit code {child.exitcode})"}
    return {"status": "ok", **out.get()}


def mean_row(planner: str, kind: str, runs: list[dict[str, Any]], total: int) -> dict[str, Any]:
    """Means over the runs that finished, with how many timed out or were skipped."""
    done = [r for r in runs if r["status"] == "ok"]
    row: dict[str, Any] = {"planner": planner, "kind": kind, "finished": len(done),
                           "timed_out": sum(r["status"] == "timed out" for r in runs),
                           "skipped": total - len(runs)}
    for k in FIGURES:
        row[k] = round(sum(r[k] for r in done) / len(done), 2) if done else None
    return row


def print_row(row: dict[str, Any]) -> None:
    cells = " ".join(f"{row[k]:>9.1f}" if row[k] is not None else f"{'-':>9}" for k in FIGURES)
    print(f"{row['planner']:12} {row['kind']:10} {cells} {row['finished']:>4}/{row['timed_out']}/"
          f"{row['skipped']}", flush=True)


def interleaved() -> list[tuple[str, str]]:
    """(kind, instruction) alternating kinds, so a budget cut still measures every kind."""
    columns = [[(kind, s) for s in ss] for kind, ss in INSTRUCTIONS.items()]
    return [pair for row in zip(*columns, strict=True) for pair in row]


def run_planner(planner: str, shared: dict[str, Any], run_timeout: float, share: float,
                results: dict[tuple[str, str], list[dict[str, Any]]]) -> None:
    """Every instruction with ``planner`` until its ``share`` of the budget (seconds) is spent."""
    started = time.perf_counter()
    for n, (kind, sentence) in enumerate(interleaved(), start=1):
        left = share - (time.perf_counter() - started)
        if left <= 0:
            print(f"{planner}: its {share:.0f} s of the budget are spent; skipping the rest",
                  file=sys.stderr, flush=True)
            return
        r = bounded(planner, sentence, shared, min(run_timeout, left))
        results.setdefault((planner, kind), []).append(r)
        figures = f"{r['seconds']:.1f} s, {r['calls']} calls" if r["status"] == "ok" else r["status"]
        print(f"{planner} [{n}/{len(interleaved())}] {kind} {sentence!r}: {figures}", file=sys.stderr,
              flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--model", default="local")
    parser.add_argument("--knowledge", default="learned")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--planners", default=",".join(PLANNERS))
    parser.add_argument("--run-timeout", type=float, default=120.0, help="seconds one run may take")
    parser.add_argument("--budget", type=float, default=900.0, help="seconds for all runs")
    args = parser.parse_args()
    shared = {"model": args.model, "knowledge": args.knowledge, "seed": args.seed}
    planners = [p.strip() for p in args.planners.split(",") if p.strip()]
    started = time.perf_counter()
    results: dict[tuple[str, str], list[dict[str, Any]]] = {}
    share = args.budget / max(len(planners), 1)
    for planner in planners:
        run_planner(planner, shared, args.run_timeout, share, results)
    print(f"{'planner':12} {'kind':10} {'calls':>9} {'prompt tok':>9} {'compl tok':>9} {'seconds':>9} "
          f"{'success':>9} finished/timed out/skipped   (means per finished instruction)")
    rows = []
    for planner in planners:
        for kind, sentences in INSTRUCTIONS.items():
            rows.append(mean_row(planner, kind, results.get((planner, kind), []), len(sentences)))
            print_row(rows[-1])
    print(json.dumps({"benchmark": "planners", "seed": args.seed, "model": args.model,
                      "scenario": SCENARIO, "knowledge": args.knowledge, "cache": False,
                      "run_timeout_s": args.run_timeout, "budget_s": args.budget,
                      "wall_s": round(time.perf_counter() - started, 1),
                      "instructions": INSTRUCTIONS, "rows": rows}))


if __name__ == "__main__":
    main()
