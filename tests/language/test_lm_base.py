"""The base loop every backend shares: cache, transcript, usage counting, schema checks."""

from __future__ import annotations

import json
import threading
from pathlib import Path

import pytest

from onsite.language import (
    ModelError,
    ModelResponseError,
    ResponseCache,
    ScoringUnsupported,
    ScriptedModel,
    read_transcript,
)

HELLO = [{"role": "user", "content": "say hello"}]
ROBOT = {"type": "object", "properties": {"robot": {"enum": ["robot1", "robot2"]}},
         "required": ["robot"]}


def test_a_completion_carries_text_tokens_time_and_no_cache_flag() -> None:
    model = ScriptedModel(["hello there"])
    c = model.complete(HELLO)
    assert (c.text, c.prompt_tokens, c.completion_tokens, c.cached) == ("hello there", 2, 2, False)
    assert c.seconds >= 0
    assert model.usage.as_dict() == {"calls": 1, "cached_calls": 0, "prompt_tokens": 2,
                                     "completion_tokens": 2, "seconds": pytest.approx(
                                         model.usage.seconds, abs=1e-3), "failed_calls": 0}


def test_the_cache_answers_a_repeated_request_without_asking_the_backend(llm_cache: Path) -> None:
    first = ScriptedModel(["one", "two"], cache=True)
    assert first.complete(HELLO).text == "one"
    again = ScriptedModel(["never asked"], cache=True)
    reply = again.complete(HELLO)
    assert (reply.text, reply.cached, again.remaining) == ("one", True, 1)
    assert again.usage.calls == 1 and again.usage.cached_calls == 1
    assert again.usage.prompt_tokens == 0 and again.usage.completion_tokens == 0
    assert any(llm_cache.joinpath("llm").rglob("*.json"))


@pytest.mark.parametrize("change", [{"max_tokens": 9}, {"temperature": 0.5}, {"seed": 1},
                                    {"schema": {"type": "string"}}])
def test_the_cache_key_covers_every_parameter(change: dict[str, object]) -> None:
    ScriptedModel(['"a"'], cache=True).complete(HELLO)
    model = ScriptedModel(['"b"'], cache=True)
    assert model.complete(HELLO, **change).text == '"b"'  # type: ignore[arg-type]


def test_the_cache_key_covers_the_model_name() -> None:
    ScriptedModel(["a"], name="one", cache=True).complete(HELLO)
    assert ScriptedModel(["b"], name="two", cache=True).complete(HELLO).text == "b"


def test_a_corrupt_cache_entry_is_ignored_and_rewritten(llm_cache: Path) -> None:
    ScriptedModel(["first"], cache=True).complete(HELLO)
    (entry,) = llm_cache.joinpath("llm").rglob("*.json")
    entry.write_text("{not json", encoding="utf-8")
    assert ScriptedModel(["fresh"], cache=True).complete(HELLO).text == "fresh"
    assert json.loads(entry.read_text(encoding="utf-8"))["text"] == "fresh"


def test_cache_off_always_asks_the_backend() -> None:
    ScriptedModel(["a"], cache=True).complete(HELLO)
    assert ScriptedModel(["b"], cache=False).complete(HELLO).text == "b"


def test_the_transcript_has_one_line_per_call(tmp_path: Path) -> None:
    path = tmp_path / "logs" / "t.jsonl"
    model = ScriptedModel(['{"robot": "robot2"}', "plain"], transcript=path,
                          scores=lambda p, c: [0.0] * len(c))
    model.complete(HELLO, schema=ROBOT, max_tokens=16, seed=3)
    model.complete(HELLO)
    model.score(HELLO, ["a", "b"])
    first, second, third = read_transcript(path)
    assert {"time", "model", "messages", "params", "response", "prompt_tokens",
            "completion_tokens", "seconds", "cached"} <= set(first)
    assert first["params"] == {"max_tokens": 16, "temperature": 0.0, "seed": 3}
    assert first["schema"] == ROBOT and first["response"] == '{"robot": "robot2"}'
    assert first["model"] == "scripted" and second["response"] == "plain"
    assert third["kind"] == "score" and third["scores"] == [0.0, 0.0]


def test_failures_are_counted_and_written_to_the_transcript(tmp_path: Path) -> None:
    path = tmp_path / "t.jsonl"
    model = ScriptedModel([], transcript=path)
    with pytest.raises(ModelError, match="no reply left"):
        model.complete(HELLO)
    assert model.usage.failed_calls == 1 and model.usage.calls == 0
    (line,) = read_transcript(path)
    assert "no reply left" in line["error"]


def test_a_reply_off_schema_is_a_typed_error_and_not_cached() -> None:
    model = ScriptedModel(['{"robot": "robot9"}', "not json"], cache=True)
    with pytest.raises(ModelResponseError, match="robot9") as err:
        model.complete(HELLO, schema=ROBOT)
    assert err.value.text == '{"robot": "robot9"}'
    with pytest.raises(ModelResponseError, match="not valid JSON"):
        model.complete(HELLO, schema=ROBOT)


def test_parsed_gives_the_json_value() -> None:
    reply = ScriptedModel(['{"robot": "robot1"}']).complete(HELLO, schema=ROBOT)
    assert reply.parsed() == {"robot": "robot1"}


def test_scoring_is_unsupported_without_a_score_function() -> None:
    model = ScriptedModel(["x"])
    assert not model.can_score
    with pytest.raises(ScoringUnsupported, match="local"):
        model.score(HELLO, ["a"])


def test_neutral_scores_are_subtracted_pointwise() -> None:
    def scores(prompt: list[dict[str, str]], options: list[str]) -> list[float]:
        bonus = 10.0 if prompt[0]["content"] == "neutral" else 0.0
        return [-float(len(o)) + bonus for o in options]

    model = ScriptedModel(scores=scores)
    neutral = [{"role": "user", "content": "neutral"}]
    assert model.score(HELLO, ["ab", "abcd"]) == [-2.0, -4.0]
    assert model.score(HELLO, ["ab", "abcd"], neutral=neutral) == [-10.0, -10.0]


def test_scores_are_cached_too() -> None:
    calls: list[int] = []

    def scores(prompt: list[dict[str, str]], options: list[str]) -> list[float]:
        calls.append(1)
        return [1.0] * len(options)

    for _ in range(2):
        ScriptedModel(scores=scores, cache=True).score(HELLO, ["a", "b"])
    assert len(calls) == 1


@pytest.mark.parametrize("bad", [float("nan"), float("-inf"), -2e6])
def test_a_score_that_is_not_a_log_probability_is_an_unusable_answer_never_cached(
        bad: float, llm_cache: Path) -> None:
    def scores(prompt: list[dict[str, str]], options: list[str]) -> list[float]:
        return [-1.0, bad][: len(options)]

    with pytest.raises(ModelResponseError, match="is not a log-probability"):
        ScriptedModel(scores=scores, cache=True).score(HELLO, ["a", "b"])
    fine = ScriptedModel(scores=lambda prompt, options: [-3.0] * len(options), cache=True)
    assert fine.score(HELLO, ["a", "b"]) == [-3.0, -3.0]  # asked: nothing was cached


@pytest.mark.parametrize(("messages", "kwargs"), [
    ([], {}),
    ([{"role": "robot", "content": "x"}], {}),
    ([{"role": "user"}], {}),
    (HELLO, {"max_tokens": 0}),
    (HELLO, {"temperature": -1.0}),
])
def test_misuse_is_a_value_error(messages: list[dict[str, str]], kwargs: dict[str, object]) -> None:
    with pytest.raises(ValueError):
        ScriptedModel(["x"]).complete(messages, **kwargs)  # type: ignore[arg-type]


def test_usage_counts_are_safe_under_threads() -> None:
    model = ScriptedModel(lambda messages: "ok")
    threads = [threading.Thread(target=lambda: [model.complete(HELLO) for _ in range(50)])
               for _ in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert model.usage.calls == 200 and model.usage.completion_tokens == 200


def test_setup_is_idempotent_and_the_model_is_a_context_manager() -> None:
    with ScriptedModel(["x"]) as model:
        model.setup()
        assert model.complete(HELLO).text == "x"


def test_a_cache_in_a_given_folder(tmp_path: Path) -> None:
    cache = ResponseCache(tmp_path / "mine")
    ScriptedModel(["a"], cache=cache).complete(HELLO)
    assert ScriptedModel(["b"], cache=cache).complete(HELLO).text == "a"
    assert any((tmp_path / "mine").rglob("*.json"))
