"""The allocation table shows each subtask's expected cost and success probability."""

from __future__ import annotations

import subprocess
import sys


def _run(planner: str) -> str:
    p = subprocess.run([sys.executable, "-m", "onsite", "run", "Bring the kettle and the mug",
                        "--scenario", "shared_floor_home", "--planner", planner],
                       capture_output=True, text=True, timeout=180)
    assert p.returncode == 0, p.stderr
    return p.stdout


def test_every_allocation_shows_its_expected_cost_and_success_probability() -> None:
    for planner in ("optimal", "grounded"):
        table = _run(planner).split("action sequence")[0]
        assert "expected s" in table and "P(success)" in table, planner
        rows = [line for line in table.splitlines() if line.startswith("│ s")]
        assert len(rows) == 2 and all(line.split("│")[5].strip() not in ("", "-") for line in rows)
