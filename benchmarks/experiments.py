"""Rerun the paper's Experiment 1 and the efficiency study; print Markdown tables for docs/benchmarks.md.

    python benchmarks/experiments.py --knowledge learned --repeats 10
    python benchmarks/experiments.py --planners grounded,random,paper,hybrid,commonsense --model local

Experiment 2 is one command: ``onsite bench exp2 [--model SPEC] [--fault robot1:halt-after-pick]``.
"""

from __future__ import annotations

import argparse
import platform

from onsite.bench.efficiency import run_efficiency, summarize_efficiency
from onsite.bench.exp1 import run_exp1, task_sets
from onsite.bench.planners import needs_model, parse_planners
from onsite.bench.tables import efficiency_rows, exp1_metric_rows, exp1_rows, markdown, paper_rows
from onsite.knowledge_sets import resolve_knowledge
from onsite.language import make_model
from onsite.scenario import load_scenario


def main() -> None:
    """Parse the options, run, print."""
    args = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    args.add_argument("--planners", default="grounded,random")
    args.add_argument("--knowledge", default="learned")
    args.add_argument("--model", default=None)
    args.add_argument("--seed", type=int, default=0)
    args.add_argument("--repeats", type=int, default=10)
    args.add_argument("--no-efficiency", action="store_true")
    opts = args.parse_args()
    names = parse_planners(opts.planners)
    model = make_model(opts.model) if any(needs_model(n) for n in names) else None
    sc = load_scenario("paper_house")
    ks = resolve_knowledge(opts.knowledge, sc, seed=opts.seed)
    seeds = list(range(opts.seed, opts.seed + opts.repeats))
    report = run_exp1(sc, ks, names, seeds, model=model)
    print(f"Machine: {platform.machine()}, {platform.system()}, Python {platform.python_version()}; "
          f"knowledge {opts.knowledge}, seeds {seeds}, model {model.name if model else '-'}\n")
    for rows in (exp1_rows(report.summary), exp1_metric_rows(report.summary), paper_rows()):
        print(markdown(rows), end="\n\n")
    if not opts.no_efficiency:
        records = run_efficiency(sc, ks, names, task_sets(sc, seeds[:5], None), model=model)
        print(markdown(efficiency_rows(summarize_efficiency(records))))


if __name__ == "__main__":
    main()
