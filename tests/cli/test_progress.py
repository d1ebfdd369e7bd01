"""Progress on the terminal: each stage of a run is named (its stage hook);
 nothing is drawn when stderr is not a terminal."""

from __future__ import annotations

import io
from pathlib import Path

from rich.console import Console

from helpers import tiny_knowledge, tiny_scenario
from onsite.cli.progress import progress_bar, stages
from onsite.pipeline import run_simulated
from onsite.planning.planners.registry import make_planner
from onsite.runs import RunHooks


def test_every_stage_is_named_in_order(tmp_path: Path) -> None:
    shown: list[str] = []
    result = run_simulated("find the apple and the sponge", tiny_scenario(tmp_path), tiny_knowledge(),
                           make_planner("grounded"), hooks=RunHooks(stage=shown.append))
    assert result.success and result.planner == "grounded"
    assert shown[:2] == ["grounded: decomposing the instruction", "grounded: allocating 2 subtask(s)"]
    assert any("executing" in s for s in shown[2:])


def test_nothing_is_drawn_off_a_terminal() -> None:
    buffer = io.StringIO()
    quiet = Console(file=buffer, force_terminal=False)
    with stages(quiet) as show:
        show("learning")
    with progress_bar("exp1", quiet) as tick:
        tick(1, 2)
    assert buffer.getvalue() == ""


def test_a_terminal_sees_the_stage() -> None:
    buffer = io.StringIO()
    with stages(Console(file=buffer, force_terminal=True, width=80)) as show:
        show("allocating 2 subtask(s)")
    assert "allocating 2 subtask(s)" in buffer.getvalue()
