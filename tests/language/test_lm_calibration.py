"""Calibration baselines: per continuation, computed once, recalled from the cache and tables."""

from __future__ import annotations

import statistics
from pathlib import Path

import pytest

from onsite.language import ScoringUnsupported, ScriptedModel
from onsite.language.baseline_tables import (
    prompts_fingerprint,
    read_table,
    set_key,
    shipped_tables,
    table_name,
    write_table,
)
from onsite.language.calibration import Calibrator
from onsite.language.types import Message

PROMPTS: list[list[Message]] = [[{"role": "user", "content": f"request {i}"}] for i in range(4)]


class Counting:
    """A score function that remembers which continuations it was asked about."""

    def __init__(self) -> None:
        self.asked: list[list[str]] = []

    def __call__(self, prompt: list[Message], options: list[str]) -> list[float]:
        self.asked.append(list(options))
        i = int(prompt[0]["content"].split()[-1])
        return [float(len(o) * (i + 1)) for o in options]


def test_a_baseline_is_the_mean_and_spread_over_the_prompts() -> None:
    model = ScriptedModel(scores=Counting())
    (mean, sd), = model.score_spread(PROMPTS, ["ab"])
    values = [2.0 * (i + 1) for i in range(4)]
    assert mean == pytest.approx(statistics.fmean(values))
    assert sd == pytest.approx(statistics.pstdev(values))


def test_only_continuations_not_known_yet_are_scored() -> None:
    fn = Counting()
    model = ScriptedModel(scores=fn)
    first = model.score_spread(PROMPTS, ["a", "bb"])
    again = model.score_spread(PROMPTS, ["bb", "ccc", "a"])
    assert fn.asked == [["a", "bb"]] * 4 + [["ccc"]] * 4
    assert again[0] == first[1] and again[2] == first[0]
    assert model.usage.calls == 8


def test_the_response_cache_keeps_each_continuation_across_models(llm_cache: Path) -> None:
    ScriptedModel(scores=Counting(), cache=True).score_spread(PROMPTS, ["a", "bb"])
    fn = Counting()
    model = ScriptedModel(scores=fn, cache=True)
    model.score_spread(PROMPTS, ["bb", "a", "dddd"])
    assert fn.asked == [["dddd"]] * 4


def test_other_prompts_or_another_model_share_nothing(llm_cache: Path) -> None:
    ScriptedModel(scores=Counting(), cache=True).score_spread(PROMPTS, ["a"])
    fn = Counting()
    ScriptedModel(scores=fn, cache=True).score_spread(PROMPTS[:3], ["a"])
    ScriptedModel(scores=fn, cache=True, name="other").score_spread(PROMPTS, ["a"])
    assert fn.asked == [["a"]] * 7


def test_a_model_that_cannot_score_says_so_and_no_prompts_is_misuse() -> None:
    with pytest.raises(ScoringUnsupported):
        ScriptedModel(["text"]).score_spread(PROMPTS, ["a"])
    with pytest.raises(ValueError, match="at least one prompt"):
        ScriptedModel(scores=Counting()).score_spread([], ["a"])
    assert ScriptedModel(scores=Counting()).score_spread(PROMPTS, []) == []


def test_the_model_keeps_a_calibrator_and_its_old_methods_ask_it() -> None:
    fn = Counting()
    model = ScriptedModel(scores=fn)
    assert isinstance(model.calibrator, Calibrator) and model.calibrator.model is model
    assert model.calibrator.unknown(PROMPTS, ["a"]) == model.unknown_spreads(PROMPTS, ["a"]) == ["a"]
    assert model.calibrator.spreads(PROMPTS, ["a"]) == model.score_spread(PROMPTS, ["a"])
    assert fn.asked == [["a"]] * 4 and model.unknown_spreads(PROMPTS, ["a", "b"]) == ["b"]


def test_a_table_is_written_extended_and_read_for_its_key_only(tmp_path: Path) -> None:
    key, name = set_key("scripted", PROMPTS), table_name("scripted", "neutral requests")
    about = {"model": "scripted", "prompts": prompts_fingerprint(PROMPTS)}
    write_table(tmp_path, name, key, about, {" cup": (-3.0, 0.5)})
    path = write_table(tmp_path, name, key, about, {" mug": (-4.0, 0.25)})
    assert path.name == "scripted.neutral-requests.json"
    assert read_table(path, key, "scripted", prompts_fingerprint(PROMPTS)) == {
        " cup": (-3.0, 0.5), " mug": (-4.0, 0.25)}
    assert read_table(path, set_key("other", PROMPTS)) == {}
    assert read_table(path, key, "other") == {}
    assert read_table(path, key, prompts_sha256=prompts_fingerprint(PROMPTS[:1])) == {}
    path.write_text("not json", encoding="utf-8")
    assert read_table(path, key) == {}


def test_shipped_tables_are_named_by_model_and_prompt_set() -> None:
    names = sorted(source.name for source in shipped_tables().values())
    assert names == [f"smollm2-135m-instruct-q4_1.neutral-{s}.json" for s in
                     ("the-most-helpful-object-is-the", "the-robot-should-bring-the", "you-need-the")]
    assert table_name("local:SmolLM2-135M-Instruct.Q4_1.gguf", "neutral You need the") == names[2]


def test_calibration_logs_its_progress_where_the_command_line_shows_warnings(
        monkeypatch: pytest.MonkeyPatch) -> None:
    import io
    import logging

    from onsite.language import calibration

    monkeypatch.setattr(calibration, "PROGRESS_EVERY", 0.0)
    stream = io.StringIO()
    handler = logging.StreamHandler(stream)
    root = logging.getLogger()
    monkeypatch.setattr(root, "level", logging.WARNING)
    root.addHandler(handler)
    try:
        ScriptedModel(scores=Counting()).score_spread(PROMPTS, ["ab", "abc"])
    finally:
        root.removeHandler(handler)
    lines = stream.getvalue().splitlines()
    assert lines[0].startswith("calibrating 2 new continuation(s) over 4 prompts")
    assert any(line.startswith("calibrating: 1 of 4 prompts") for line in lines)
    assert lines[-1].startswith("calibrated 2 continuation(s) in")
