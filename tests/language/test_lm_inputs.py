"""Inputs that used to crash the language layer: empty choices, undecodable bytes, bad caches."""

from __future__ import annotations

import json
import logging
import os
import subprocess
import sys
from pathlib import Path
from typing import Any

import pytest
import yaml

from onsite.language import EmptyChoice, LocalModel, ModelError, ScriptedModel, read_transcript
from onsite.language.response_cache import ResponseCache, cache_key

HELLO = [{"role": "user", "content": "say hello"}]
ROOT = Path(__file__).resolve().parents[2]


@pytest.mark.parametrize("schema", [
    {"enum": []},
    {"type": "object", "properties": {"subtasks": {"type": "array", "items": {
        "type": "object", "properties": {"object": {"enum": []}}}}}},
    {"anyOf": []},
    {"type": "array", "items": {"type": []}},
])
def test_an_empty_choice_never_reaches_the_backend(schema: dict[str, object]) -> None:
    model = ScriptedModel(['"never"'])
    with pytest.raises(EmptyChoice, match="empty list"):
        model.complete(HELLO, schema=schema)
    assert model.requests == [] and model.remaining == 1


def test_an_empty_choice_is_a_model_error_and_a_value_error() -> None:
    assert issubclass(EmptyChoice, ModelError) and issubclass(EmptyChoice, ValueError)


def test_an_empty_enum_does_not_load_or_crash_the_local_model() -> None:
    model = LocalModel(cache=False)
    with pytest.raises(EmptyChoice):
        model.complete(HELLO, schema={"enum": []})
    assert model._llm is None  # refused before the weights were even loaded


def test_a_property_named_like_a_keyword_is_not_an_empty_choice() -> None:
    schema = {"type": "object", "properties": {"enum": {}, "type": {"type": "string"}}}
    assert ScriptedModel(['{"type": "a"}']).complete(HELLO, schema=schema).parsed() == {"type": "a"}


def empty_scenario(tmp_path: Path) -> Path:
    """The tiny two-robot scenario with no objects at all."""
    from helpers import tiny_scenario_dict

    data = tiny_scenario_dict()
    data["objects"] = []
    path = tmp_path / "empty.yaml"
    path.write_text(yaml.safe_dump(data), encoding="utf-8")
    return path


@pytest.mark.slow
def test_a_scenario_with_no_objects_does_not_crash_the_embedded_model(tmp_path: Path) -> None:
    p = subprocess.run([sys.executable, "-m", "onsite", "run", "Get ready for a bath",
                        "--scenario", str(empty_scenario(tmp_path)), "--planner", "paper",
                        "--json"], capture_output=True, text=True, timeout=120, cwd=tmp_path)
    assert p.returncode == 1 and "Traceback" not in p.stderr, (p.returncode, p.stderr[-500:])
    result = json.loads(p.stdout)  # refused: nothing the robots know was asked for
    assert result["subtasks"] == [] and result["llm"]["calls"] == 0


@pytest.fixture(scope="module")
def empty_world(tmp_path_factory: pytest.TempPathFactory) -> tuple[Any, Any]:
    """The scenario with no objects and its learned knowledge (learned once)."""
    from onsite.knowledge_sets import resolve_knowledge
    from onsite.scenario import load_scenario

    scenario = load_scenario(empty_scenario(tmp_path_factory.mktemp("empty")))
    return scenario, resolve_knowledge("learned", scenario, seed=0)


@pytest.mark.parametrize("planner", ["paper", "hybrid", "commonsense", "grounded"])
def test_no_planner_asks_about_a_scenario_with_no_objects(empty_world: tuple[Any, Any],
                                                          planner: str) -> None:
    from onsite.pipeline import run_simulated
    from onsite.planning.planners.registry import make_planner

    model = ScriptedModel(['{"subtasks": []}'], scores=lambda p, c: [0.0] * len(c))
    result = run_simulated("Get ready for a bath", *empty_world, make_planner(planner, model=model))
    assert result.subtasks == [] and model.requests == [] and result.llm["calls"] == 0


SURROGATES = "bring the caf\udce9 mug \udcff\ud800"


def test_undecodable_bytes_neither_break_the_key_nor_the_cache(tmp_path: Path) -> None:
    assert cache_key({"m": SURROGATES}) != cache_key({"m": "bring the caf mug"})
    transcript = tmp_path / "t.jsonl"
    model = ScriptedModel(["fine"], cache=True, transcript=transcript)
    message = [{"role": "user", "content": SURROGATES}]
    assert model.complete(message).text == "fine"
    sent = model.requests[0].messages[0]["content"]
    sent.encode("utf-8")  # the backend got valid text
    assert sent.startswith("bring the caf\ufffd mug")
    assert read_transcript(transcript)[0]["messages"][0]["content"] == sent
    again = ScriptedModel(["asked"], cache=True)
    assert again.complete(message).cached


def test_undecodable_bytes_in_an_instruction_are_one_line_and_exit_2(tmp_path: Path) -> None:
    code = ("import sys\nfrom onsite.cli import main\n"
            "sys.argv = ['onsite', 'run', 'Find the apple \\udce9', '--planner', 'grounded',"
            " '--json']\nmain()\n")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                       timeout=120, cwd=tmp_path)
    assert "Traceback" not in p.stderr, p.stderr
    assert p.returncode == 2 and p.stderr.count("\n") == 1 and "UTF-8" in p.stderr


@pytest.mark.parametrize("where", ["a file", "a file inside"])
def test_a_cache_folder_that_cannot_be_made_turns_the_cache_off(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture,
    where: str
) -> None:
    blocker = tmp_path / "blocker"
    blocker.write_text("not a folder", encoding="utf-8")
    monkeypatch.setenv("ONSITE_CACHE_DIR", str(blocker if where == "a file" else blocker / "x"))
    with caplog.at_level(logging.WARNING):
        model = ScriptedModel(["one", "two"], cache=True)
        assert model.complete(HELLO).text == "one"
        assert model.complete(HELLO).text == "two"  # nothing was cached
    warnings = [r.getMessage() for r in caplog.records if "response cache is off" in r.getMessage()]
    assert len(warnings) == 1 and "ONSITE_CACHE_DIR" in warnings[0]


def test_a_cache_folder_given_as_a_file_turns_the_cache_off(tmp_path: Path) -> None:
    blocker = tmp_path / "blocker"
    blocker.write_text("x", encoding="utf-8")
    cache = ResponseCache(blocker)
    cache.put("ab" * 32, {"text": "t"})
    assert cache.get("ab" * 32) is None and cache.folder is None


@pytest.mark.slow
def test_the_cli_runs_with_an_unusable_cache_folder(tmp_path: Path) -> None:
    blocker = tmp_path / "blocker"
    blocker.write_text("x", encoding="utf-8")
    env = {**os.environ, "ONSITE_CACHE_DIR": str(blocker)}
    p = subprocess.run([sys.executable, "-m", "onsite", "run", "Find the apple", "--planner",
                        "hybrid", "--knowledge", "paper_tables", "--model", "local"],
                       capture_output=True, text=True, timeout=300, cwd=tmp_path, env=env)
    assert p.returncode == 0 and "Traceback" not in p.stderr, p.stderr[-800:]
    assert p.stderr.count("response cache is off") == 1 and "Result: success" in p.stdout


def test_a_reply_with_undecodable_text_is_cleaned(tmp_path: Path) -> None:
    transcript = tmp_path / "t.jsonl"
    model = ScriptedModel(['{"robot": "r\udcff"}'], transcript=transcript)
    reply = model.complete(HELLO)
    assert reply.text == '{"robot": "r\ufffd"}'
    assert read_transcript(transcript)[0]["response"] == reply.text


@pytest.mark.parametrize("entry", [{"text": "x", "prompt_tokens": "many"},
                                   {"text": "x", "completion_tokens": -1},
                                   {"text": 3}, ["not", "a", "dict"]])
def test_a_cache_entry_of_the_wrong_shape_is_ignored(llm_cache: Path, entry: object) -> None:
    ScriptedModel(["first"], cache=True).complete(HELLO)
    (path,) = llm_cache.joinpath("llm").rglob("*.json")
    path.write_text(json.dumps(entry), encoding="utf-8")
    assert ScriptedModel(["fresh"], cache=True).complete(HELLO).text == "fresh"
