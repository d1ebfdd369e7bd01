"""The planner of docs/architecture.md, run as its reader would: it must keep working."""

from __future__ import annotations

import re
import runpy
from pathlib import Path

import pytest

from onsite.planning import unregister_planner

DOC = Path(__file__).parents[1] / "docs" / "architecture.md"


def example() -> str:
    """The page's python block."""
    blocks = re.findall(r"```python\n(.*?)```", DOC.read_text(), re.DOTALL)
    assert len(blocks) == 1, "the page has one complete example"
    return str(blocks[0])


def test_the_example_needs_only_the_front_door() -> None:
    imports = [line.strip() for line in example().splitlines()
               if re.match(r"\s*(import|from)\s", line)]
    assert imports == ["import onsite"]


def test_the_example_plans_and_runs_on_the_paper_house(tmp_path: Path,
                                                      capsys: pytest.CaptureFixture[str]) -> None:
    script = tmp_path / "my_planner.py"
    script.write_text(example())
    try:
        done = runpy.run_path(str(script), run_name="__main__")
    finally:
        unregister_planner("most_certain")
    result = done["result"]
    assert result.planner == "most_certain" and result.success
    assert sorted(result.delivered) == ["apple", "banana"]
    assert {st.object: result.allocation[st.id].robot for st in result.subtasks} == {
        "apple": "robot1", "banana": "robot2"}
    out = capsys.readouterr().out
    assert "apple -> robot1 : robot1 is the most certain where the apple is" in out
    assert "delivered ['apple', 'banana']" in out
