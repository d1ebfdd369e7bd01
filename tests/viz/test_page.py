"""The replay page as a file: self-contained, its data complete, user text escaped."""

from __future__ import annotations

import json
import re
from typing import Any

from onsite.knowledge import KnowledgeSet
from onsite.pipeline import RunResult
from onsite.scenario import Scenario
from onsite.viz import Replay, build_replay, render_page

SVG_NS = "http://www.w3.org/2000/svg"


def page_json(page: str) -> Any:
    """The run's data embedded in a replay page."""
    found = re.search(r'<script id="data" type="application/json">(.*?)</script>', page, re.S)
    assert found is not None
    return json.loads(found.group(1))


def test_nothing_is_fetched(replay: Replay) -> None:
    page = render_page(replay)
    assert "<link" not in page and " src=" not in page and "@import" not in page
    urls = set(re.findall(r"https?://[^\s\"'`)]+", page))
    assert urls == {SVG_NS}  # the SVG namespace is a name, never requested


def test_the_embedded_data_is_the_run(replay: Replay) -> None:
    data = page_json(render_page(replay))
    run = replay.run
    assert [r["id"] for r in data["robots"]] == list(replay.plan.robots)
    assert [len(r["steps"]) for r in data["robots"]] == [len(t.steps) for t in run.robots.values()]
    assert [a["robot"] for a in data["allocation"]] == [run.allocation[s.id].robot for s in run.subtasks]
    assert len(data["rooms"]) == len(replay.plan.rooms) and data["end"] == replay.end
    assert data["object"] == run.subtasks[0].object


def test_user_text_cannot_break_out_of_the_page(run: RunResult, house: Scenario,
                                                tables: KnowledgeSet) -> None:
    nasty = run.model_copy(update={"instruction": "</script><script>alert(1)</script> & <b>"})
    page = render_page(build_replay(nasty, house.site, tables))
    assert page.count("<script") == 2 and page.count("</script>") == 2
    assert page_json(page)["instruction"] == nasty.instruction
    assert "<title>onsite replay: &lt;/script&gt;" in page
