"""`onsite prompts show`: the exact messages of each stage."""

from __future__ import annotations

from helpers import onsite


def test_lean_tables_hold_only_the_allocated_rows() -> None:
    args = ["prompts", "show", "find the apple and the cup", "--knowledge", "paper_tables"]
    lean, full = onsite(*args), onsite(*args, "--tables", "full")
    assert lean.returncode == full.returncode == 0
    assert "apple = [0.248, 0.008, 0.005, 0.009, 0.730]" in lean.stdout
    assert "banana =" not in lean.stdout and "banana =" in full.stdout
    assert '"List of probabilities that an object exists"' in lean.stdout
    assert len(lean.stdout) < len(full.stdout)


def test_decompose_has_the_few_shot_examples() -> None:
    p = onsite("prompts", "show", "Get ready for a bath", "--stage", "decompose",
               "--knowledge", "paper_tables")
    assert p.returncode == 0
    assert "Prepare for the excursion." in p.stdout and "SubTask 2: Bring a backpack." in p.stdout


def test_plan_and_commonsense_stages() -> None:
    plan = onsite("prompts", "show", "find the banana", "--stage", "plan", "--knowledge", "paper_tables")
    assert "object_detection (object_name)" in plan.stdout and "USER : succeeded" in plan.stdout
    cs = onsite("prompts", "show", "find the banana", "--stage", "commonsense",
                "--knowledge", "paper_tables")
    assert "parent_room: [" in cs.stdout and "List of probabilities" not in cs.stdout


def test_bad_stage_is_one_line_exit_2() -> None:
    p = onsite("prompts", "show", "find the banana", "--stage", "dream")
    assert p.returncode == 2 and p.stderr.count("\n") == 1 and "decompose" in p.stderr
