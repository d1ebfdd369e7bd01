"""Benchmark the embedded language model on this machine.

    python benchmarks/language_models.py [--threads N] [--repeats R] [--seed S]

Prints the load time, generation speed (tokens per second), the time to score 10
continuations after one prompt: decoded together after one evaluation of the prompt (the
default), one after another after it, and with the prompt evaluated once per continuation (no
reuse), with the speed-ups, the time to hash the weights for the response
cache's key (once, then remembered), and how long a planner waits for a model server that
accepts connections but never answers (a deadline of ``--deadline`` seconds per call); the
last line is the same as one JSON object.
"""

from __future__ import annotations

import argparse
import json
import os
import platform
import socket
import statistics
import time
from typing import Any

import onsite.language.fingerprint as fingerprint
from onsite.knowledge_sets import paper_tables
from onsite.language import LocalModel, OpenAIModel
from onsite.pipeline import run_simulated
from onsite.planning.planners.registry import make_planner
from onsite.scenario import load_scenario

HOUSE = (
    "You allocate household retrieval tasks to robots. Each robot knows only its own part of"
    " the home. robot1 covers the kitchen, the dining room and the living room; robot2 covers"
    " the bathroom, the bedroom and the study; robot3 covers the entrance, the garage and the"
    " laundry room. Object-presence probabilities learned by each robot: robot1 - apple:"
    " kitchen 0.62, dining room 0.31, living room 0.07; banana: kitchen 0.55, dining room 0.40;"
    " cup: kitchen 0.48, living room 0.30; remote control: living room 0.81. robot2 -"
    " toothbrush: bathroom 0.90; towel: bathroom 0.64, bedroom 0.20; book: study 0.71, bedroom"
    " 0.25; glasses: bedroom 0.52, study 0.38. robot3 - umbrella: entrance 0.77; shoes:"
    " entrance 0.69, laundry room 0.12; toolbox: garage 0.93; detergent: laundry room 0.88."
)
PROMPT = [{"role": "system", "content": HOUSE},
          {"role": "user", "content": "The user asks for a towel. Which place should be searched"
           " first? Answer with the place only."}]
PLACES = ["kitchen", "dining room", "living room", "bathroom", "bedroom", "study", "entrance",
          "garage", "laundry room", "balcony"]
GENERATE = ["List ten household objects, one per line.",
            "Describe a tidy kitchen in a few sentences.",
            "Explain how a robot could find a lost cup at home."]


def measure_load(threads: int | None) -> tuple[LocalModel, float]:
    """Load the embedded model; the model and the seconds it took."""
    model = LocalModel(cache=False, n_threads=threads)
    started = time.perf_counter()
    model.setup()
    return model, time.perf_counter() - started


def measure_generation(model: LocalModel, seed: int, max_tokens: int = 64) -> dict[str, float]:
    """Tokens per second over a few different prompts (prompt evaluation included)."""
    rates, tokens = [], 0
    for text in GENERATE:
        reply = model.complete([{"role": "user", "content": text}], max_tokens=max_tokens,
                               seed=seed)
        rates.append(reply.completion_tokens / reply.seconds)
        tokens += reply.completion_tokens
    return {"tokens_per_second": statistics.median(rates), "tokens": tokens}


MODES = {"together": (True, True), "one_by_one": (True, False), "fresh": (False, False)}


def measure_scoring(model: LocalModel, repeats: int) -> dict[str, Any]:
    """Median milliseconds to score the 10 places: continuations decoded together after one
    evaluation of the prompt, one after another after it, and with the prompt evaluated afresh
    for each."""
    times: dict[str, list[float]] = {mode: [] for mode in MODES}
    results: dict[str, list[float]] = {}
    for _ in range(repeats):
        for mode, (reuse, parallel) in MODES.items():
            model.reset()  # each run starts from an empty context: nothing carried over
            model.reuse_prefix, model.parallel_scoring = reuse, parallel
            started = time.perf_counter()
            results[mode] = model.score(PROMPT, PLACES)
            times[mode].append(time.perf_counter() - started)
    model.reuse_prefix, model.parallel_scoring = True, True
    drift = max(abs(a - b) for mode in MODES
                for a, b in zip(results[mode], results["fresh"], strict=True))
    ms = {mode: statistics.median(times[mode]) * 1e3 for mode in MODES}
    best = PLACES[max(range(len(PLACES)), key=lambda i: results["together"][i])]
    return {"prompt_tokens": model.count_tokens(PROMPT), "continuations": len(PLACES),
            **{f"{mode}_ms": value for mode, value in ms.items()},
            "speedup_together": ms["fresh"] / ms["together"],
            "speedup_one_by_one": ms["fresh"] / ms["one_by_one"],
            "max_score_difference": drift, "top_place": best}


def measure_fingerprint(model: LocalModel) -> dict[str, float]:
    """Seconds to hash the weights the first time, and to look the digest up again."""
    path = model.weights()
    fingerprint._memo.clear()
    started = time.perf_counter()
    fingerprint.file_digest(path)
    first = time.perf_counter() - started
    started = time.perf_counter()
    fingerprint.file_digest(path)
    return {"megabytes": round(path.stat().st_size / 1e6, 1), "first_seconds": round(first, 3),
            "again_seconds": round(time.perf_counter() - started, 6)}


def measure_hung_server(deadline: float) -> dict[str, float]:
    """Wall seconds of one run per language-model planner against a server that never answers."""
    listener = socket.socket()
    listener.bind(("127.0.0.1", 0))
    listener.listen(64)  # connections queue up; nothing ever answers them
    url = f"http://127.0.0.1:{listener.getsockname()[1]}/v1"
    scenario, knowledge = load_scenario("paper_house"), paper_tables()
    out = {}
    for name in ("hybrid", "paper"):
        model = OpenAIModel("hung", base_url=url, timeout=deadline, cache=False)
        started = time.perf_counter()
        result = run_simulated("Find the apple", scenario, knowledge, make_planner(name, model=model))
        out[name] = round(time.perf_counter() - started, 2)
        out[f"{name}_calls"] = result.llm["calls"]
    listener.close()
    return out


def main() -> None:
    """Run the measurements and print them."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--threads", type=int, default=None, help="llama.cpp threads")
    parser.add_argument("--repeats", type=int, default=5, help="scoring repeats (median)")
    parser.add_argument("--seed", type=int, default=0, help="generation seed")
    parser.add_argument("--deadline", type=float, default=10.0,
                        help="seconds per model call against the hung server")
    args = parser.parse_args()
    model, load = measure_load(args.threads)
    print(f"model: {model.name}  threads: {model.n_threads}  seed: {args.seed}")
    print(f"load: {load:.2f} s")
    generation = measure_generation(model, args.seed)
    print(f"generation: {generation['tokens_per_second']:.1f} tokens/s"
          f" ({generation['tokens']} tokens over {len(GENERATE)} prompts)")
    scoring = measure_scoring(model, args.repeats)
    print(f"scoring {scoring['continuations']} continuations after a"
          f" {scoring['prompt_tokens']}-token prompt: {scoring['together_ms']:.0f} ms decoded"
          f" together after one prompt evaluation ({scoring['speedup_together']:.1f}x),"
          f" {scoring['one_by_one_ms']:.0f} ms one after another"
          f" ({scoring['speedup_one_by_one']:.1f}x), {scoring['fresh_ms']:.0f} ms with the"
          f" prompt evaluated for each (scores agree within"
          f" {scoring['max_score_difference']:.1e})")
    digest = measure_fingerprint(model)
    print(f"cache key of the weights: {digest['first_seconds']:.2f} s to hash"
          f" {digest['megabytes']} MB once, then {digest['again_seconds'] * 1e6:.0f} µs")
    model.close()
    hung = measure_hung_server(args.deadline)
    print(f"a server that never answers, deadline {args.deadline:g} s per call: 'Find the apple'"
          f" takes {hung['hybrid']:.1f} s with hybrid ({hung['hybrid_calls']} calls),"
          f" {hung['paper']:.1f} s with paper ({hung['paper_calls']} calls)")
    record = {"benchmark": "language_models", "model": model.name, "seed": args.seed,
              "threads": model.n_threads, "cpus": os.cpu_count(), "machine": platform.machine(),
              "python": platform.python_version(), "load_seconds": round(load, 3),
              "generation": generation, "scoring": scoring, "fingerprint": digest,
              "hung_server": {"deadline": args.deadline, "scenario": "paper_house",
                              "knowledge": "paper_tables", **hung}}
    print(json.dumps(record))


if __name__ == "__main__":
    main()
