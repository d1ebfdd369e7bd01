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


BAD = {
    "empty instruction": ["run", ""],
    "unknown scenario": ["run", "find the apple", "--scenario", "no_such_house"],
    "broken scenario file": ["run", "find the apple", "--scenario", "{broken}"],
    "unknown knowledge": ["run", "find the apple", "--knowledge", "nonsense"],
    "broken knowledge file": ["run", "find the apple", "--knowledge", "{bad_knowledge}"],
    "unknown planner": ["run", "find the apple", "--planner", "clever"],
    "unknown fault": ["run", "find the apple", "--fault", "robot1:explode"],
    "seed not a number": ["run", "find the apple", "--seed", "abc"],
    "fleet name with a slash": ["fleet", "down", "--fleet-name", "a/b"],
    "old fleet spelling, bad name": ["fleet", "down", "--fleet", "a/b"],
    "no planner in the list": ["bench", "exp1", "--planners", ","],
}


@pytest.mark.parametrize("args", list(BAD.values()), ids=list(BAD))
def test_bad_input_exits_2_with_one_line(tmp_path: Path, args: list[str]) -> None:
    broken = tmp_path / "broken.yaml"
    broken.write_text("zones: [")
    bad_knowledge = tmp_path / "k.json"
    bad_knowledge.write_text("{not json")
    p = onsite(*[a.format(broken=broken, bad_knowledge=bad_knowledge) for a in args])
    assert p.returncode == 2, p.stderr
    lines = [ln for ln in p.stderr.splitlines() if ln.strip() and not ln.startswith("note: ")]
    assert "Traceback" not in p.stderr
    assert len(lines) == 1 and lines[0].startswith("error: "), p.stderr


def test_the_old_fleet_spelling_still_names_the_fleet() -> None:
    old, new = onsite("fleet", "down", "--fleet", "nosuch"), onsite("fleet", "down", "--fleet-name", "nosuch")
    assert old.returncode == new.returncode == 2
    assert old.stderr == "note: --fleet NAME is now --fleet-name NAME\n" + new.stderr
    assert "fleet nosuch is not up" in new.stderr


def test_version_names_the_package() -> None:
    from importlib.metadata import version

    p = onsite("--version")
    assert p.returncode == 0 and p.stdout == f"onsite {version('onsite')}\n"


@pytest.mark.parametrize("args", [["scenarios"], ["knowledge", "show", "--knowledge", "paper_tables"]])
def test_listing_commands(args: list[str]) -> None:
    p = onsite(*args)
    assert p.returncode == 0, p.stderr
    assert "paper_house" in p.stdout or ("tooth_paste" in p.stdout and "kitchen: [kitchen" in p.stdout)
