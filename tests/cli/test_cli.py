"""The command line as a user runs it: real processes, exit codes, one-line errors."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from helpers import onsite


def test_run_json_has_the_documented_keys() -> None:
    p = onsite("run", "Could you please find an apple and a banana?", "--json",
               "--knowledge", "paper_tables", "--planner", "grounded")
    assert p.returncode == 0, p.stderr
    out = json.loads(p.stdout)
    for key in ("instruction", "scenario", "subtasks", "allocation", "robots", "delivered",
                "success", "makespan", "llm"):
        assert key in out
    assert out["success"] and out["subtasks"][0] == {**out["subtasks"][0], "object": "apple"}
    step = out["robots"]["robot1"]["steps"][0]
    assert set(step) >= {"step", "skill", "argument", "outcome", "reason", "start", "end"}


def test_run_prints_tables() -> None:
    p = onsite("run", "find the banana", "--knowledge", "paper_tables", "--planner", "grounded")
    assert p.returncode == 0, p.stderr
    assert "robot2 action sequence" in p.stdout and "Makespan" in p.stdout


def _bad(tmp_path: Path) -> list[list[str]]:
    broken = tmp_path / "broken.yaml"
    broken.write_text("zones: [")
    bad_knowledge = tmp_path / "k.json"
    bad_knowledge.write_text("{not json")
    return [
        ["run", ""],
        ["run", "find the apple", "--scenario", "no_such_house"],
        ["run", "find the apple", "--scenario", str(broken)],
        ["run", "find the apple", "--knowledge", "nonsense"],
        ["run", "find the apple", "--knowledge", str(bad_knowledge)],
        ["run", "find the apple", "--planner", "clever"],
        ["run", "find the apple", "--fault", "robot1:explode"],
        ["run", "find the apple", "--seed", "abc"],
    ]


def test_bad_input_exits_2_with_one_line(tmp_path: Path) -> None:
    for args in _bad(tmp_path):
        p = onsite(*args)
        assert p.returncode == 2, (args, p.stderr)
        lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
        assert "Traceback" not in p.stderr, args
        assert len(lines) == 1 and lines[0].startswith("error: "), (args, p.stderr)


@pytest.mark.parametrize("args", [["scenarios"], ["knowledge", "show", "--knowledge", "paper_tables"]])
def test_listing_commands(args: list[str]) -> None:
    p = onsite(*args)
    assert p.returncode == 0, p.stderr
    assert "paper_house" in p.stdout or ("tooth_paste" in p.stdout and "kitchen: [kitchen" in p.stdout)
