"""The embedded model in process: deterministic, JSON by grammar, scoring with a shared prompt."""

from __future__ import annotations

import math
import subprocess
import sys

import pytest

from onsite.language import LocalModel, make_model

pytestmark = pytest.mark.slow

FRUIT = [{"role": "user", "content": "Name one fruit."}]
WHERE = [{"role": "system", "content": "You answer with one place in a home."},
         {"role": "user", "content": "Where is the toothbrush usually kept?"}]
PLACES = ["bathroom", "kitchen", "garage", "bedroom"]


def test_generation_is_deterministic_at_temperature_zero(local_model: LocalModel) -> None:
    first = local_model.complete(FRUIT, max_tokens=5)
    local_model.score(WHERE, PLACES[:2])  # other work in between must not change the answer
    second = local_model.complete(FRUIT, max_tokens=5)
    assert first.text == second.text and first.text.strip()
    assert 0 < first.completion_tokens <= 5 and first.prompt_tokens > 5


def test_a_schema_with_an_enum_constrains_the_output(local_model: LocalModel) -> None:
    schema = {"type": "object", "properties": {"robot": {"enum": ["robot1", "robot2"]}},
              "required": ["robot"]}
    prompt = [{"role": "user", "content": "robot2 is in the kitchen. Which robot should fetch"
               " the apple from the kitchen? Reply in JSON."}]
    reply = local_model.complete(prompt, schema=schema, max_tokens=16)
    assert reply.parsed()["robot"] in ("robot1", "robot2")


def test_scores_are_log_probabilities(local_model: LocalModel) -> None:
    scores = local_model.score(WHERE, PLACES)
    assert len(scores) == 4 and all(s < 0 for s in scores)
    assert scores[0] == max(scores)  # a toothbrush belongs in the bathroom


def test_reusing_the_prompt_gives_the_same_scores_as_evaluating_it_afresh(
    local_model: LocalModel,
) -> None:
    options = ["living room", *PLACES[:2]]
    counted = []
    results = []
    local_model.parallel_scoring = False  # the same decode shapes: the same numbers
    for reuse in (True, False):
        local_model.reset()
        local_model.reuse_prefix = reuse
        before = local_model.usage.prompt_tokens
        results.append(local_model.score(WHERE, options))
        counted.append(local_model.usage.prompt_tokens - before)
    local_model.reuse_prefix, local_model.parallel_scoring = True, True
    assert results[0] == pytest.approx(results[1], abs=1e-3)
    assert counted[1] > 2 * counted[0]  # the prompt was evaluated once, not three times


def test_pmi_subtracts_the_neutral_prompt(local_model: LocalModel) -> None:
    neutral = [{"role": "user", "content": "Name a place."}]
    plain = local_model.score(WHERE, PLACES)
    base = local_model.score(neutral, PLACES)
    pmi = local_model.score(WHERE, PLACES, neutral=neutral)
    assert pmi == pytest.approx([a - b for a, b in zip(plain, base, strict=True)], abs=1e-6)


def test_multi_token_continuations_sum_their_tokens(local_model: LocalModel) -> None:
    (short,) = local_model.score(WHERE, ["bath"])
    (longer,) = local_model.score(WHERE, ["bathroom cabinet drawer"])
    assert math.isfinite(short) and longer < 0


def test_llama_cpp_stays_off_the_terminal() -> None:
    code = ("from onsite.language import make_model\n"
            "m = make_model('local', cache=False)\n"
            "m.complete([{'role': 'user', 'content': 'Hi'}], max_tokens=2)\n"
            "m.complete([{'role': 'user', 'content': 'Hi'}], max_tokens=8,\n"
            "           schema={'type': 'object', 'properties': {'a': {'enum': ['x', 'y']}}})\n"
            "m.score([{'role': 'user', 'content': 'Hi'}], ['there', 'you all'])\n"
            "m.close()\n")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout == "" and done.stderr == ""


def test_the_local_model_counts_usage_and_caches() -> None:
    model = make_model("local")
    first = model.complete(FRUIT, max_tokens=4)
    again = make_model("local").complete(FRUIT, max_tokens=4)
    assert again.cached and again.text == first.text
    assert model.usage.calls == 1 and model.usage.completion_tokens == first.completion_tokens


def test_continuations_decoded_together_score_as_one_after_another(
    local_model: LocalModel,
) -> None:
    words = ["bathroom", "kitchen cupboard", "garage shelf", "bedroom drawer", "hall",
             "living room sofa", "dining table", "attic box"] * 20  # more than one decode holds
    results = []
    for parallel in (True, False):
        local_model.parallel_scoring = parallel
        results.append(local_model.score(WHERE, words))
    local_model.parallel_scoring = True
    # llama.cpp's sums depend on the batch's shape (up to a few tenths of a nat here)
    assert results[0] == pytest.approx(results[1], abs=0.3)
    assert sorted(range(8), key=lambda i: results[0][i]) == sorted(
        range(8), key=lambda i: results[1][i])
    assert results[0][:8] == pytest.approx(results[0][8:16], abs=0.3)


def test_an_assistant_answer_is_continued_not_closed(local_model: LocalModel) -> None:
    started = [*WHERE, {"role": "assistant", "content": "It is kept in the"}]
    (open_turn,) = local_model.score(started, [" bathroom"])
    (closed_turn,) = local_model.score(WHERE, ["It is kept in the bathroom"])
    assert open_turn > -5 and open_turn > closed_turn
