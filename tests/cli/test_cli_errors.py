"""Misuse of the command line: exit code 2 and one line on stderr that says what to fix."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from helpers import tiny_scenario_dict
from onsite.cli import run_cli


def cli(capsys: pytest.CaptureFixture[str], *args: str) -> tuple[int, str, str]:
    """Run the command line in this process: exit code, stdout, stderr."""
    code = run_cli(list(args))
    out, err = capsys.readouterr()
    return code, out, err


def one_line_error(capsys: pytest.CaptureFixture[str], *args: str) -> str:
    code, _, err = cli(capsys, *args)
    lines = [ln for ln in err.splitlines() if ln.strip()]
    assert code == 2 and len(lines) == 1 and lines[0].startswith("error: "), (args, code, err)
    return lines[0]


@pytest.mark.parametrize("command", [["run", "find the apple"], ["learn"], ["bench", "exp1"],
                                     ["bench", "exp2"], ["knowledge", "show"]])
def test_a_negative_seed(capsys: pytest.CaptureFixture[str], command: list[str]) -> None:
    line = one_line_error(capsys, *command, "--seed", "-1")
    assert "'--seed'" in line and "greater than or equal to 0" in line
    assert f"onsite {' '.join(c for c in command if not c.startswith('find'))} --help" in line


@pytest.mark.parametrize(("fault", "words"), [
    ("robot1:halt-at-step:²", "a whole number from 1"),
    ("robot1:halt-at-step:0", "a whole number from 1"),
    ("robot2:block:nowhere", "'nowhere' is not a room of robot2's zone"),
    ("robot2:block:living_room", "'living_room' is not a room of robot2's zone"),
    ("robot9:halt-after-pick", "ROBOT one of robot1, robot2"),
])
def test_bad_faults(capsys: pytest.CaptureFixture[str], fault: str, words: str) -> None:
    for command in (["run", "find the apple"], ["bench", "exp2"]):
        assert words in one_line_error(capsys, *command, "--fault", fault)


@pytest.mark.parametrize("spec", [",", " , ,", ""])
def test_planners_naming_no_planner(capsys: pytest.CaptureFixture[str], spec: str) -> None:
    assert "names no planner" in one_line_error(capsys, "bench", "exp1", "--planners", spec)


def test_json_is_a_flag_and_the_old_form_says_so(capsys: pytest.CaptureFixture[str]) -> None:
    line = one_line_error(capsys, "bench", "exp1", "--json", "exp1.json")
    assert "--json is a flag" in line and "--out FILE" in line


def test_unknown_options_and_commands(capsys: pytest.CaptureFixture[str]) -> None:
    assert "No such option" in one_line_error(capsys, "run", "x", "--colour", "red")
    assert "No such command 'bogus'" in one_line_error(capsys, "bogus")
    assert "Missing argument" in one_line_error(capsys, "run")


def test_scenario_files_that_used_to_crash(capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    latin1 = tmp_path / "latin1.yaml"
    latin1.write_bytes(b"name: caf\xe9\n")
    nested = tmp_path / "nested.yaml"
    nested.write_text("x: " + "[" * 100_000 + "]" * 100_000)
    data = tiny_scenario_dict()
    data["learning"] = {"words_per_session": [5, 1]}
    words = tmp_path / "words.yaml"
    words.write_text(yaml.safe_dump(data))
    for path, expected in [(latin1, "not UTF-8 text"), (nested, "nested"),
                           (words, "learning.words_per_session")]:
        assert expected in one_line_error(capsys, "learn", "--scenario", str(path), "--out",
                                          str(tmp_path / "k"))


def test_task_files_take_their_own_type_labels_but_no_blank_one(capsys: pytest.CaptureFixture[str],
                                                                tmp_path: Path) -> None:
    tasks = tmp_path / "tasks.jsonl"
    task = {"id": "a", "type": "fruit", "instruction": "find the apple", "objects": ["apple"]}
    tasks.write_text(json.dumps(task) + "\n")
    args = ("bench", "exp1", "--planners", "grounded", "--tasks", str(tasks), "--knowledge", "paper_tables")
    code, out, _ = cli(capsys, *args, "--json")
    assert code == 0 and json.loads(out)["summary"]["grounded"]["by_type"] == {"fruit": [1, 1]}
    tasks.write_text(json.dumps({**task, "type": "\t"}) + "\n")
    assert f"{tasks}:1: type: Value error, a type label is printable text" in one_line_error(capsys, *args)


def test_a_full_disk_is_one_line_and_a_failure() -> None:
    with open("/dev/full", "w") as full:
        p = subprocess.run([sys.executable, "-m", "onsite", "knowledge", "show", "--knowledge",
                            "paper_tables"], stdout=full, stderr=subprocess.PIPE, text=True, timeout=120)
    lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
    assert p.returncode == 1 and lines == ["error: cannot write the output: No space left on device"]


def test_calibrate_needs_a_scoring_model_and_a_readable_home(capsys: pytest.CaptureFixture[str],
                                                             tmp_path: Path) -> None:
    assert "cannot score" in one_line_error(capsys, "calibrate", "--model", "scripted")
    missing = tmp_path / "nowhere.yaml"
    assert "nowhere.yaml" in one_line_error(capsys, "calibrate", "--scenario", str(missing))
