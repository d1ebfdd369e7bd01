"""The replay page as a file: self-contained, its data complete, user text escaped."""

from __future__ import annotations

import json
import math
import re
from itertools import combinations
from typing import Any

from onsite.knowledge import KnowledgeSet
from onsite.pipeline import RunResult
from onsite.scenario import Scenario
from onsite.viz import Replay, build_replay, render_page
from onsite.viz.page import page_data
from onsite.viz.palette import (
    BACKGROUND,
    GATHER_FILL,
    HALT_COLOUR,
    HEAT_HIGH,
    HEAT_LOW,
    OUTCOME_COLOURS,
    REALLOCATION_COLOUR,
    ROBOT_COLOURS,
    ZONE_FILLS,
    heat,
    rgb,
)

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


def _far(a: str, b: str, at_least: float) -> bool:
    """Whether two colours are at least ``at_least`` apart (Euclidean, 0-255 channels)."""
    return math.dist(rgb(a), rgb(b)) >= at_least


def test_colours_never_mean_two_things() -> None:
    """Robots apart from the outcomes and from every grey of the heat scale; heat 0 apart from
    every room's own fill and from the page."""
    scale = [heat(i / 20) for i in range(21)]
    others = [*OUTCOME_COLOURS.values(), *scale, GATHER_FILL, *ZONE_FILLS, HALT_COLOUR,
              REALLOCATION_COLOUR]
    for a, b in combinations(ROBOT_COLOURS, 2):
        assert _far(a, b, 100), (a, b)
    for robot in ROBOT_COLOURS:
        assert all(_far(robot, other, 75) for other in others), robot
    for fill in [*ZONE_FILLS, GATHER_FILL, BACKGROUND]:
        assert _far(heat(0.0), fill, 25), fill
    assert heat(0.0) == HEAT_LOW and heat(1.0) == HEAT_HIGH


def test_a_halted_robot_comes_with_when_and_why(halted_replay: Replay) -> None:
    robots = {r["id"]: r for r in page_data(halted_replay)["robots"]}
    trace = halted_replay.run.robots["robot1"]
    assert robots["robot1"]["halted"] and robots["robot1"]["halt_time"] == trace.end
    assert robots["robot1"]["halt_reason"] == trace.halt_reason == "robot halted: emergency stop"
    assert robots["robot1"]["halt_said"] == "emergency stop"
    assert not robots["robot2"]["halted"] and robots["robot2"]["halt_time"] is None
    assert len({r["colour"] for r in robots.values()}) == len(robots)


def test_a_robot_the_run_does_not_list_stands_at_its_start(run: RunResult, house: Scenario,
                                                           tables: KnowledgeSet) -> None:
    only = run.model_copy(update={"robots": {"robot1": run.robots["robot1"]}})
    replay = build_replay(only, house.site, tables)
    robot2 = next(r for r in page_data(replay)["robots"] if r["id"] == "robot2")
    assert robot2["frames"] == [[0.0, *replay.plan.spot("robot2", "front_of_stairs")]]
    assert robot2["steps"] == [] and not robot2["halted"]
