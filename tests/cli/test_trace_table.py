"""The action table says what each place put down."""

from __future__ import annotations

from rich.console import Console

from onsite.cli.render import trace_table
from onsite.core.skills import Skill, Status
from onsite.execution.trace import RobotTrace, Step


def test_a_place_lists_what_it_put_down() -> None:
    steps = [Step(step=1, skill=Skill.PICK, argument="kettle", outcome=Status.SUCCEEDED, start=0, end=8),
             Step(step=2, skill=Skill.PLACE, argument="entrance", outcome=Status.SUCCEEDED, start=8,
                  end=13, placed=["kettle"])]
    console = Console(width=200, record=True)
    console.print(trace_table("robot2", RobotTrace(steps=steps)))
    text = console.export_text()
    assert "entrance (put down kettle)" in text
