"""Everyday requests with several objects: every scorer side by side, rules chosen by
leave-one-set-out.

    python benchmarks/everyday.py [--seed S] [--gguf OTHER.gguf] [--features DIR] [--out FILE]

Each scorer's per-request evidence is computed once, in a process of its own (so its peak
memory is its own), and kept in DIR: the embedded SmolLM2-135M (closed-set calibrated
relevance), multilingual-e5-small from the ``embed`` extra (calibrated sentence similarity),
another GGUF model if given (``--gguf``), and no model at all (the robots' place words, label
words, and the support of labels seen together or sharing a name word); with SmolLM2, its
second guess once the best label is said (one more scoring call), and with e5 how close two
labels' names are; with both, the model's own lists of things to bring (plain completion of a
few-shot prompt, greedy and four seeded samples, two prompt wordings), each item grounded to
the home's labels by the lexicon or by e5 (``onsite.bench.ambiguous_lists``). Every
candidate's rule (the set rule's share, floor, maximum and weak-evidence bar; a similarity
weight or a similarity bar; the weights of the second guess, of the names' similarity and of
being seen together; how the lists count) is chosen by leave-one-set-out over the five
development sets (benchmarks/tasks/ambiguous_*.jsonl): each set's figures come from the rule
chosen on the other four. The rule chosen on all five is then run once on the held-out sets
(``onsite.bench.ambiguous_fresh``: the first and the second) and on the paper's Experiment 2.
Prints one table (acceptable sets, recall, objects per request, seconds per request, memory),
the ceiling of any set rule on each candidate's evidence (a perfect choice among its first 2,
3, 4 or 6 labels), and what recall costs the kept candidate when it weighs more in the choice;
writes everything, with seed, models and rules, to ``--out``.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

from onsite.bench.ambiguous import default_task_files
from onsite.bench.ambiguous_compare import (
    Choice,
    Pairs,
    Row,
    Rule,
    by_part,
    ceiling,
    choose,
    features,
    grid,
    infer_row,
    list_grid,
    list_seconds,
)
from onsite.bench.ambiguous_fresh import write_exp2, write_fresh, write_fresh2

OUT = Path(__file__).resolve().parent / "results" / "everyday.json"
DEV = ["dev", "heldout", "heldout2", "heldout3", "heldout4"]
KEPT = "SmolLM2, e5 agrees to join (default with the embed extra)"
FIRST = [2, 3, 4, 6]
RECALL_WEIGHTS = [1.0, 2.0, 4.0]


def peak_mib() -> float:
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


def compute(scorer: str, gguf: str | None, files: list[Path], seed: int, out: Path) -> None:
    """One scorer's evidence for every request, with its seconds and this process's memory."""
    before = peak_mib()
    model: Any = None
    embedder: Any = None
    if scorer in ("smollm2", "gguf"):
        from onsite.language import LocalModel

        model = LocalModel(Path(gguf) if scorer == "gguf" and gguf else None, cache=False)
        name = model.name
    elif scorer == "lists":
        from onsite.bench.ambiguous_lists import list_features, llama_generator
        from onsite.language import LocalModel
        from onsite.language.sentences import embedded_embedder

        model, embedder = LocalModel(None, cache=False), embedded_embedder()
        if embedder is None:
            raise SystemExit("the lists scorer needs the embed extra: pip install 'onsite[embed]'")
        started = time.perf_counter()
        rows = list_features(files, seed, llama_generator(model), embedder,
                             lambda line: print(line, flush=True))
        config = {"scorer": scorer, "model": f"{model.name} + {embedder.name}", "seed": seed,
                  "files": [f.name for f in files], "load": list(os.getloadavg()),
                  "cpus": os.cpu_count(), "wall_seconds": round(time.perf_counter() - started, 1),
                  "memory_mib": round(peak_mib() - before, 1), "peak_mib": round(peak_mib(), 1)}
        out.write_text(json.dumps({"config": config, "requests": rows}))
        return
    elif scorer == "e5":
        from onsite.language.sentences import embedded_embedder

        embedder = embedded_embedder()
        if embedder is None:
            raise SystemExit("the e5 scorer needs the embed extra: pip install 'onsite[embed]'")
        name = embedder.name
    else:
        name = "none"
    started = time.perf_counter()
    rows, support = features(files, seed, model, embedder, lambda line: print(line, flush=True))
    config = {"scorer": scorer, "model": name, "seed": seed, "files": [f.name for f in files],
              "load": list(os.getloadavg()), "cpus": os.cpu_count(),
              "wall_seconds": round(time.perf_counter() - started, 1),
              "memory_mib": round(peak_mib() - before, 1), "peak_mib": round(peak_mib(), 1)}
    out.write_text(json.dumps({"config": config, "support": support, "requests": rows}))


def evidence_files(args: argparse.Namespace, files: list[Path]) -> dict[str, dict[str, Any]]:
    """Each scorer's evidence, computed in a child process unless DIR already holds it."""
    scorers = ["smollm2", "e5", "lists", "none"] + (["gguf"] if args.gguf else [])
    out = {}
    for scorer in scorers:
        path = args.features / f"{scorer}.json"
        if not path.is_file():
            cmd = [sys.executable, __file__, "--compute", scorer, "--seed", str(args.seed),
                   "--features", str(args.features)] + (["--gguf", args.gguf] if args.gguf else [])
            subprocess.run(cmd, check=True, stdout=subprocess.DEVNULL)
        out[scorer] = json.loads(path.read_text())
    return out


def merged(lm: dict[str, Any], e5: dict[str, Any] | None, second: bool = False,
           lists: dict[str, Any] | None = None) -> list[Row]:
    """The model's rows with the sentence similarity of the same requests added; with
    ``second``, the second guess's call is counted in the seconds (and used), else dropped;
    with ``lists``, the generated lists (their seconds are counted by the rule that reads
    them)."""
    fits = {(r["part"], r["id"]): r for r in e5["requests"]} if e5 else {}
    written = {(r["part"], r["id"]): r["lists"] for r in lists["requests"]} if lists else {}
    rows = []
    for r in lm["requests"]:
        other = fits.get((r["part"], r["id"]))
        extra = r.get("second_seconds", 0.0) if second else 0.0
        rows.append({**r, "fit": other["fit"] if other else {},
                     "second": r.get("second", {}) if second else {},
                     "lists": written.get((r["part"], r["id"]), {}),
                     "seconds": r["seconds"] + extra + (other["seconds"] if other else 0.0)})
    return rows


def candidates(ev: dict[str, dict[str, Any]]) -> list[tuple[str, list[Row], list[Rule], list[str]]]:
    """(name, rows, rules tried, scorers used) for every candidate."""
    out = [("SmolLM2, today's rule", merged(ev["smollm2"], None), [Rule()], ["smollm2"]),
           ("SmolLM2, rule re-chosen", merged(ev["smollm2"], None), list(grid(1.0, [0.0], False)),
            ["smollm2"]),
           ("e5 alone", merged(ev["none"], ev["e5"]), list(grid(0.0, [1.0], False)), ["e5"]),
           ("SmolLM2 + e5 in the evidence", merged(ev["smollm2"], ev["e5"]),
            list(grid(1.0, [0.25, 0.5, 1.0], False)), ["smollm2", "e5"]),
           (KEPT, merged(ev["smollm2"], ev["e5"]), list(grid(1.0, [0.0], True)), ["smollm2", "e5"]),
           ("SmolLM2, e5 agrees, + its second guess (one more call)",
            merged(ev["smollm2"], ev["e5"], second=True),
            list(grid(1.0, [0.0], True, seconds=(0.25, 0.5, 1.0))), ["smollm2", "e5"]),
           ("SmolLM2, e5 agrees, + names' similarity (e5) as support",
            merged(ev["smollm2"], ev["e5"]), list(grid(1.0, [0.0], True, similars=(0.25, 0.5, 1.0))),
            ["smollm2", "e5"]),
           ("SmolLM2, e5 agrees, seen-together weight re-chosen", merged(ev["smollm2"], ev["e5"]),
            list(grid(1.0, [0.0], True, together=(0.0, 0.25, 0.5, 1.0))), ["smollm2", "e5"]),
           *list_candidates(ev),
           ("no model: places, names, seen together", merged(ev["none"], None),
            list(grid(0.0, [0.0], False)), ["none"])]
    if "gguf" in ev:
        out.insert(2, (f"{ev['gguf']['config']['model']}, rule re-chosen", merged(ev["gguf"], None),
                       list(grid(1.0, [0.0], False)), ["gguf"]))
    return out


LIST_MODES = {"join": "SmolLM2, e5 agrees, + generated lists as join evidence",
              "vote": "SmolLM2, e5 agrees, + generated lists as a vote (may promote)",
              "gate": "SmolLM2, e5 agrees or a generated list names it",
              "only": "SmolLM2, only labels a generated list names join"}


def list_candidates(ev: dict[str, dict[str, Any]]) -> list[tuple[str, list[Row], list[Rule], list[str]]]:
    """The generated-list candidates (each mode of ``ListUse``), when their evidence is there."""
    if "lists" not in ev:
        return []
    rows = merged(ev["smollm2"], ev["e5"], lists=ev["lists"])
    return [(name, rows, list(list_grid(mode)), ["smollm2", "e5"]) for mode, name in LIST_MODES.items()]


def rule_text(rule: Rule) -> str:
    s = rule.settings
    gate = f", similarity bar {s.fit_bar}" if rule.gate else ""
    return (f"lm {rule.lm}, similarity {rule.fit}{gate}, share {s.join_share}, floor {s.floor}, "
            f"at most {s.max_objects}, weak-evidence bar {s.abstain_below}, second guess "
            f"{rule.second}, names' similarity {rule.similar}, seen together {s.cooccurrence_weight}"
            + (f", lists: {dataclasses.asdict(rule.lists)}" if rule.lists else ""))


def evaluate(name: str, rows: list[Row], rules: list[Rule], support: dict[str, Pairs],
             recall: float = 1.0) -> dict[str, Any]:
    """A candidate's rule chosen by leave-one-set-out, its figures, and its ceiling."""
    dev = [r for r in rows if r["part"] in DEV]
    choice: Choice = choose(dev, support, rules, recall)
    held = [r for r in rows if r["part"] not in DEV]
    fig = by_part(held, support, choice.rule)
    inferred = {r["id"]: infer_row(r, support[r["scenario"]], choice.rule) for r in held}
    return {"name": name, "rule": rule_text(choice.rule), "dev": choice.loso,
            "dev_rules": {p: rule_text(r) for p, r in choice.loso_rules.items()},
            "heldout": fig, "inferred": inferred, "ceiling": ceilings(rows, choice),
            "seconds": sum(r["seconds"] + list_seconds(r, choice.rule.lists) for r in rows) / len(rows)}


def ceilings(rows: list[Row], choice: Choice) -> dict[str, dict[str, dict[str, float]]]:
    """Per part and first-k: a perfect set rule's figures on the evidence of the rule used for
    that part (the one chosen without it on a development part)."""
    out: dict[str, dict[str, dict[str, float]]] = {}
    for part in dict.fromkeys(r["part"] for r in rows):
        rule = choice.loso_rules.get(part, choice.rule)
        mine = [r for r in rows if r["part"] == part]
        out[part] = {str(k): ceiling(mine, rule, k) for k in FIRST}
    return out


def row_cells(name: str, figs: dict[str, float], seconds: float, memory: float) -> str:
    return (f"| {name} | {figs['acceptable']:.0%} | {figs['recall']:.2f} | {figs['precision']:.2f} "
            f"| {figs['objects']:.2f} | {seconds:.2f} | {memory:.0f} |")


def mean_of(parts: dict[str, dict[str, float]]) -> dict[str, float]:
    keys = ["acceptable", "recall", "precision", "objects"]
    return {k: sum(parts[p][k] for p in DEV) / len(DEV) for k in keys}


def report(results: list[dict[str, Any]], memory: dict[str, float], used: dict[str, list[str]]) -> None:
    head = ("| candidate | acceptable | recall | precision | objects/request | s/request | MiB |\n"
            "|---|---|---|---|---|---|---|")
    for part in [*DEV, "mean of the five (leave-one-set-out)", "fresh", "fresh2", "exp2"]:
        print(f"\n{part}\n{head}")
        for res in results:
            figs = (mean_of(res["dev"]) if part.startswith("mean") else
                    res["dev"].get(part) or res["heldout"].get(part))
            if figs:
                print(row_cells(res["name"], figs, res["seconds"],
                                sum(memory[s] for s in used[res["name"]])))
    for res in results:
        print(f"\n{res['name']}: chosen on all five: {res['rule']}; field trip -> "
              f"{res['inferred'].get('exp2')}")
    report_ceilings(results)


def report_ceilings(results: list[dict[str, Any]]) -> None:
    """The ceiling table: a perfect set rule's acceptable sets and recall on each evidence."""
    cells = " | ".join(f"first {k}" for k in FIRST)
    print("\nceiling: the best label kept, then every acceptable label among the first k and no "
          f"other (acceptable / recall)\n| candidate | part | {cells} |\n|---|---|"
          + "---|" * len(FIRST))
    for res in results:
        dev = {str(k): mean_of({p: res["ceiling"][p][str(k)] for p in DEV}) for k in FIRST}
        for part, figs in [("development (mean of five)", dev), ("fresh", res["ceiling"]["fresh"])]:
            line = " | ".join(f"{figs[str(k)]['acceptable']:.0%} / {figs[str(k)]['recall']:.2f}"
                              for k in FIRST)
            print(f"| {res['name']} | {part} | {line} |")


def report_tradeoff(rows: list[Row], rules: list[Rule], support: dict[str, Pairs]) -> list[dict[str, Any]]:
    """The kept candidate's rule chosen with recall weighed 1, 2 and 4 times acceptable sets."""
    print("\nwhat recall costs (the kept candidate, recall weighed more in the choice)\n"
          "| recall weight | dev acceptable | dev recall | dev objects | fresh acceptable | "
          "fresh recall | fresh objects | rule |\n|---|---|---|---|---|---|---|---|")
    out = []
    for weight in RECALL_WEIGHTS:
        res = evaluate(KEPT, rows, rules, support, recall=weight)
        dev, fresh = mean_of(res["dev"]), res["heldout"]["fresh"]
        print(f"| {weight} | {dev['acceptable']:.0%} | {dev['recall']:.2f} | {dev['objects']:.2f} "
              f"| {fresh['acceptable']:.0%} | {fresh['recall']:.2f} | {fresh['objects']:.2f} "
              f"| {res['rule']} |")
        out.append({"recall_weight": weight, **res})
    return out


def list_config() -> dict[str, Any]:
    """How the generated lists were made, for the output."""
    from onsite.bench import ambiguous_lists as al

    return {"prompts": al.PROMPTS, "samples": al.SAMPLES, "temperature": al.TEMPERATURE,
            "max_tokens": al.MAX_TOKENS, "seeds": "greedy at the seed, samples at seed + 1 ...",
            "stop": "end of line", "grounding": "lexicon (1.0) or e5 cosine of item and form"}


def held_out_lists(ev: dict[str, dict[str, Any]]) -> dict[str, dict[str, list[str]]]:
    """The lists the model wrote for each held-out request, per prompt (greedy first)."""
    if "lists" not in ev:
        return {}
    return {f"{r['part']} {r['id']}": {p: [ls["text"] for ls in lists] for p, lists in r["lists"].items()}
            for r in ev["lists"]["requests"] if r["part"] not in DEV}


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--gguf", default=None, help="another GGUF model to compare (local:PATH)")
    ap.add_argument("--features", type=Path, default=None, help="folder for the evidence files")
    ap.add_argument("--out", type=Path, default=OUT)
    ap.add_argument("--compute", default=None, help=argparse.SUPPRESS)
    args = ap.parse_args()
    args.features = args.features or Path(tempfile.mkdtemp(prefix="everyday-"))
    args.features.mkdir(parents=True, exist_ok=True)
    files = [*default_task_files(), write_fresh(args.features / "ambiguous_fresh.jsonl"),
             write_fresh2(args.features / "ambiguous_fresh2.jsonl"),
             write_exp2(args.features / "ambiguous_exp2.jsonl")]
    if args.compute:
        compute(args.compute, args.gguf, files, args.seed, args.features / f"{args.compute}.json")
        return
    ev = evidence_files(args, files)
    support = ev["e5"]["support"]
    memory = {k: v["config"]["memory_mib"] for k, v in ev.items()}
    found = candidates(ev)
    results = [evaluate(name, rows, rules, support) for name, rows, rules, _ in found]
    used = {name: scorers for name, _, _, scorers in found}
    report(results, memory, used)
    kept = next(f for f in found if f[0] == KEPT)
    tradeoff = report_tradeoff(kept[1], kept[2], support)
    config = {"seed": args.seed, "scorers": {k: v["config"] for k, v in ev.items()},
              "dev_parts": DEV, "objective": "acceptable sets + recall, each part alike",
              "lists": list_config()}
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(json.dumps({"config": config, "results": results, "tradeoff": tradeoff,
                                    "held_out_lists": held_out_lists(ev)}, indent=1))
    print(f"\nwrote {args.out}")


if __name__ == "__main__":
    main()
