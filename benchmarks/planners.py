"""Cost of each planner on the embedded model: LLM calls, tokens and seconds per instruction.

    python benchmarks/planners.py [--model local] [--knowledge learned] [--seed 0]

Runs every planner end to end (plan + simulated execution) on explicit and ambiguous
instructions with the response cache off, and prints one row per planner and kind, then a
JSON line with the seed, model, scenario, knowledge and figures.
"""

from __future__ import annotations

import argparse
import json
import time

from onsite.knowledge_sets import resolve_knowledge
from onsite.language import make_model
from onsite.pipeline import run_instruction
from onsite.planning.planners import make_planner
from onsite.scenario import load_scenario

INSTRUCTIONS = {
    "explicit": ["Could you please find an apple and a banana?", "I need you to locate penguin doll.",
                 "Search for the cup and the towel."],
    "ambiguous": ["Get ready for a bath", "I want to make a fruit smoothie", "Prepare breakfast."],
}
PLANNERS = ["grounded", "hybrid", "commonsense", "paper"]


def measure(planner: str, instruction: str, args: argparse.Namespace) -> dict[str, float]:
    """One run with a fresh, uncached model: calls, tokens, seconds, success."""
    scenario = load_scenario("paper_house")
    knowledge = resolve_knowledge(args.knowledge, scenario, seed=args.seed)
    model = make_model(args.model, cache=False)
    model.setup()
    started = time.perf_counter()
    r = run_instruction(instruction, scenario, knowledge,
                        make_planner(planner, seed=args.seed, model=model), seed=args.seed)
    return {"calls": r.llm["calls"], "prompt_tokens": r.llm["prompt_tokens"],
            "completion_tokens": r.llm["completion_tokens"],
            "seconds": time.perf_counter() - started, "success": float(r.success)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--model", default="local")
    parser.add_argument("--knowledge", default="learned")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    rows = []
    print(f"{'planner':12} {'kind':10} {'calls':>6} {'prompt tok':>10} {'compl tok':>9} "
          f"{'seconds':>8} {'success':>7}   (means per instruction)")
    for planner in PLANNERS:
        for kind, sentences in INSTRUCTIONS.items():
            runs = [measure(planner, s, args) for s in sentences]
            mean = {k: sum(r[k] for r in runs) / len(runs) for k in runs[0]}
            rows.append({"planner": planner, "kind": kind, **{k: round(v, 2) for k, v in mean.items()}})
            print(f"{planner:12} {kind:10} {mean['calls']:6.1f} {mean['prompt_tokens']:10.0f} "
                  f"{mean['completion_tokens']:9.0f} {mean['seconds']:8.1f} {mean['success']:7.2f}")
    print(json.dumps({"benchmark": "planners", "seed": args.seed, "model": args.model,
                      "scenario": "paper_house", "knowledge": args.knowledge,
                      "instructions": INSTRUCTIONS, "rows": rows}))


if __name__ == "__main__":
    main()
