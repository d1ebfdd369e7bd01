"""The generated lists as evidence for the comparison of scorers (``benchmarks/everyday.py``).

For every request the gate leaves candidates for, the model completes a few-shot list prompt
("Things to bring:") as plain text, greedy and with a few seeded samples, once per prompt
variant; each list's items are kept with their similarity to every label of the home
(``onsite.planning.decompose.listing``), so that any grounding bar can be tried later without
a model call.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from onsite.bench.ambiguous import part_name, read_ambiguous
from onsite.bench.ambiguous_compare import Row, world
from onsite.language.sentences import Embedder
from onsite.planning.decompose.inference import candidates_for
from onsite.planning.decompose.listing import LIST_PROMPT, item_similarity, parse_items

# A second wording of the prompt: three generic examples instead of two.
THREE_EXAMPLES = LIST_PROMPT.replace(
    "Request: {request}",
    "Request: I want to write a letter.\nThings to bring: paper, pen, envelope, stamp\n\n"
    "Request: {request}")
PROMPTS = {"two": LIST_PROMPT, "three": THREE_EXAMPLES}
SAMPLES = 4
TEMPERATURE = 0.7
MAX_TOKENS = 24
Generate = Callable[[str, float, int], str]


def llama_generator(model: Any) -> Generate:
    """Plain (not chat) completion with a loaded local model's llama.cpp handle, stopping at the
    end of the line; ``(prompt, temperature, seed) -> text``."""
    model.setup()

    def generate(prompt: str, temperature: float, seed: int) -> str:
        with model._lock:
            out = model._llm.create_completion(prompt, max_tokens=MAX_TOKENS, temperature=temperature,
                                               seed=seed, stop=["\n"])
        return str(out["choices"][0]["text"])

    return generate


def list_features(files: list[Path], seed: int, generate: Generate, embedder: Embedder,
                  progress: Callable[[str], None] = lambda _: None) -> list[Row]:
    """Per request and prompt: the greedy list, then ``SAMPLES`` sampled ones (seeds
    ``seed + 1 ...``), each as its items' similarity to every label, with their seconds."""
    rows: list[Row] = []
    for f in files:
        for t in read_ambiguous(f):
            ctx = world(t.scenario, seed)
            candidates, _ = candidates_for(t.instruction, ctx)
            lists: dict[str, list[Any]] = {}
            for name, prompt in PROMPTS.items():
                lists[name] = [] if not candidates else [
                    _one(generate, prompt.format(request=" ".join(t.instruction.split())),
                         temp, s, ctx, embedder)
                    for temp, s in [(0.0, seed), *((TEMPERATURE, seed + k) for k in range(1, SAMPLES + 1))]]
            rows.append({"part": part_name(f), "id": t.id, "scenario": t.scenario, "lists": lists})
            progress(f"{rows[-1]['part']} {t.id}")
    return rows


def _one(generate: Generate, prompt: str, temperature: float, seed: int, ctx: Any,
         embedder: Embedder) -> dict[str, Any]:
    started = time.perf_counter()
    text = generate(prompt, temperature, seed)
    items = parse_items(text)
    sims = item_similarity(items, ctx, embedder)
    return {"text": text, "seconds": round(time.perf_counter() - started, 4),
            "similarity": {i: {lb: round(v, 4) for lb, v in s.items()} for i, s in sims.items()}}
