"""Prompt size of the allocation prompt: lean tables (rows of the objects allocated) vs full.

    python benchmarks/prompt_tables.py [--knowledge learned|paper_tables] [--seed N]

Prints tokens per Experiment 1 instruction (embedded model's tokenizer) for both modes, the
saving, and a JSON line with the seed, model, scenario and knowledge.
"""

from __future__ import annotations

import argparse
import json
import statistics

from onsite.bench.tasks import generate_tasks
from onsite.context import planning_view
from onsite.knowledge_sets import resolve_knowledge
from onsite.language import LocalModel
from onsite.planning.decompose.lexicon import Lexicon, decompose_by_lexicon
from onsite.prompts import allocate_messages
from onsite.scenario import load_scenario


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--knowledge", default="learned")
    parser.add_argument("--seed", type=int, default=0)
    args = parser.parse_args()
    scenario = load_scenario("paper_house")
    ctx = planning_view(scenario.site, resolve_knowledge(args.knowledge, scenario, seed=args.seed))
    model = LocalModel(cache=False)
    sizes: dict[str, list[int]] = {"lean": [], "full": []}
    for task in generate_tasks(scenario, seed=args.seed):
        subtasks = decompose_by_lexicon(task.instruction, Lexicon(ctx.labels)).subtasks
        for mode in sizes:
            sizes[mode].append(model.count_tokens(allocate_messages(subtasks, ctx, mode)))  # type: ignore[arg-type]
    lean, full = statistics.fmean(sizes["lean"]), statistics.fmean(sizes["full"])
    print(f"allocation prompt, {len(sizes['lean'])} instructions ({args.knowledge} knowledge):")
    print(f"  full tables: {full:.0f} tokens per instruction")
    print(f"  lean tables: {lean:.0f} tokens per instruction")
    print(f"  lean saves {full - lean:.0f} tokens ({1 - lean / full:.0%})")
    print(json.dumps({"benchmark": "prompt_tables", "seed": args.seed, "model": model.name,
                      "scenario": scenario.name, "knowledge": args.knowledge,
                      "tokens_full": round(full, 1), "tokens_lean": round(lean, 1)}))


if __name__ == "__main__":
    main()
