"""One convention across commands: flags, --out, --planner(s), --knowledge, --seed, help texts."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

from onsite.cli import names, run_cli

COMMANDS = [["run"], ["learn"], ["models"], ["scenarios"], ["knowledge", "show"], ["knowledge", "plot"],
            ["bench", "exp1"], ["bench", "exp2"], ["bench", "efficiency"], ["bench", "tasks"],
            ["prompts", "show"]]


def help_of(capsys: pytest.CaptureFixture[str], *command: str) -> str:
    assert run_cli([*command, "--help"]) == 0
    return " ".join(capsys.readouterr().out.split())


def test_help_texts_show_the_librarys_names(capsys: pytest.CaptureFixture[str]) -> None:
    from onsite.planning.planners.registry import PLANNERS

    text = help_of(capsys, "run")
    assert f"--planner NAME One of: {', '.join(PLANNERS)}. [default: {names.default_planner()}]" in text
    assert f"(repeatable):{names.fault_forms()}.".replace(" ", "") in text.replace(" ", "")
    assert f"[default: {names.default_knowledge()}]" in text and "${" not in text
    assert f"[default: {names.default_scenario()}]" in text


def test_the_exp2_defaults_are_the_librarys(capsys: pytest.CaptureFixture[str]) -> None:
    from onsite.bench import exp2

    text = help_of(capsys, "bench", "exp2")
    assert f"[default: {exp2.EXP2_SCENARIO}]" in text and f"[default: {exp2.EXP2_INSTRUCTION}]" in text
    assert names.default_knowledge() == exp2.EXP2_KNOWLEDGE


def test_the_command_line_imports_no_registry_until_asked() -> None:
    code = ("import sys, onsite.cli\n"
            "heavy = {'onsite.planning.planners.registry', 'onsite.knowledge_sets', 'onsite.scenario'}\n"
            "print(sorted(heavy & set(sys.modules)))\n")
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert p.returncode == 0 and p.stdout.strip() == "[]", p.stderr


@pytest.mark.parametrize("command", COMMANDS)
def test_flags_take_no_value_and_seeds_say_what_they_seed(capsys: pytest.CaptureFixture[str],
                                                          command: list[str]) -> None:
    text = help_of(capsys, *command)
    assert "<bool>" not in text
    if "--json" in text:
        assert "--json Print the result as one JSON object on stdout." in text
    if "--out" in text:
        assert re.search(r"--out (DIR|PNG|JSONL|JSON) ", text), "--out names what it writes"
    if "--seed" in text:
        assert re.search(r"--seed N Seed \w", text) and "0<=x" in text


def test_knowledge_show_seed_is_about_knowledge(capsys: pytest.CaptureFixture[str]) -> None:
    text = help_of(capsys, "knowledge", "show")
    assert "the knowledge is learned with" in text and "simulator" not in text


def test_exp2_shows_its_default_planner(capsys: pytest.CaptureFixture[str]) -> None:
    assert f"--planner NAME One of: {', '.join(names.planner_names())}. [default: hybrid]" in help_of(
        capsys, "bench", "exp2")


def test_the_top_help_states_the_conventions(capsys: pytest.CaptureFixture[str]) -> None:
    text = help_of(capsys)
    for words in ["--json prints the result as one JSON object on stdout", "--out PATH is the file",
                  "--planner NAME", "exit code 2"]:
        assert words in text


def test_comparisons_take_planner_or_planners(capsys: pytest.CaptureFixture[str]) -> None:
    text = help_of(capsys, "bench", "exp1")
    assert "--planners, --planner A,B,..." in text


def test_knowledge_plot_takes_every_knowledge_set(tmp_path: Path) -> None:
    out = tmp_path / "k.png"
    p = subprocess.run([sys.executable, "-m", "onsite", "knowledge", "plot", "--knowledge",
                        "paper_tables", "--out", str(out)], capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert out.read_bytes()[:4] == b"\x89PNG"
