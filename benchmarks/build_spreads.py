"""Build the calibration baselines shipped for the embedded model.

Everyday-request inference contrasts each form's score with its scores for a fixed set of
neutral requests (``onsite.planning.decompose.relevance``). Those baselines depend only on the
model, the phrasing and the form, so they are computed here once, for a vocabulary of
household objects and every built-in home's labels and aliases, and shipped in
``src/onsite/language/baselines/``: a home whose forms are all there needs no calibration at
its first request. A form missing from them is calibrated at first use and kept in the
response cache.

    python benchmarks/build_spreads.py [--vocabulary FILE] [--out FOLDER] [--threads N]

Forms already in the tables are kept as they are; only new ones are computed. Each table is
named by model and prompt set (``smollm2-135m-instruct-q4_1.neutral-you-need-the.json``) and
records its key, the model (with the GGUF file's sha256), the prompts' fingerprint, the phrasing
and the number of neutral requests. Prints the forms, how many (form, phrasing) pairs were
computed, the seconds.
"""

from __future__ import annotations

import argparse
import json
import time
from pathlib import Path

from onsite.language import LocalModel
from onsite.language.baseline_tables import prompts_fingerprint, table_name, write_table
from onsite.planning.decompose.relevance import NEUTRAL_REQUESTS, PHRASINGS, neutral_prompts
from onsite.planning.decompose.words import forms_of
from onsite.scenario import builtin_scenarios, load_scenario

HERE = Path(__file__).resolve().parent
VOCABULARY = HERE / "vocabulary" / "household_objects.txt"
OUT = HERE.parent / "src" / "onsite" / "language" / "baselines"


def vocabulary(path: Path) -> list[str]:
    """The forms of a vocabulary file and of every built-in home, without repeats."""
    words = [line.strip().lower() for line in path.read_text(encoding="utf-8").splitlines()]
    homes = [f for name in builtin_scenarios()
             for fs in forms_of(load_scenario(name).site.labels).values() for f in fs]
    return list(dict.fromkeys(w for w in [*words, *homes] if w and not w.startswith("#")))


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--vocabulary", type=Path, default=VOCABULARY)
    parser.add_argument("--out", type=Path, default=OUT)
    parser.add_argument("--threads", type=int, default=None)
    args = parser.parse_args()
    forms = vocabulary(args.vocabulary)
    model = LocalModel(cache=False, n_threads=args.threads)
    started = time.perf_counter()
    new = 0
    options = [" " + f for f in forms]
    for question, answer in PHRASINGS:
        prompts = neutral_prompts((question, answer))
        new += len(model.calibrator.unknown(prompts, options))
        spreads = model.calibrator.spreads(prompts, options)
        about = {"model": model.cache_identity(), "prompts": prompts_fingerprint(prompts),
                 "phrasing": [question, answer], "neutral_requests": len(NEUTRAL_REQUESTS)}
        path = write_table(args.out, table_name(model.name, f"neutral {answer}"),
                           model.calibrator.key(prompts), about,
                           dict(zip(options, spreads, strict=True)))
        print(f"{path.name}: {len(forms)} forms, phrasing {answer!r}")
    seconds = time.perf_counter() - started
    print(json.dumps({"forms": len(forms), "phrasings": len(PHRASINGS),
                      "neutral_requests": len(NEUTRAL_REQUESTS), "computed": new,
                      "seconds": round(seconds, 1),
                      "computed_per_second": round(new / seconds, 2) if new else None,
                      "threads": model.n_threads, "model": model.name,
                      "tokens": model.usage.prompt_tokens}))


if __name__ == "__main__":
    main()
