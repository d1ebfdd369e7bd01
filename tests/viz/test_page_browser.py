"""The replay page in a real headless Chromium, as a person would see it."""

from __future__ import annotations

import shutil
import tempfile
from collections.abc import Iterator
from itertools import combinations
from pathlib import Path
from typing import Any

import pytest

from onsite.knowledge import KnowledgeSet
from onsite.occupancy import load_map
from onsite.pipeline import RunResult
from onsite.scenario import Scenario
from onsite.viz import Replay, build_replay, write_page
from viz.shared_home import shared_replay, shared_run
from viz.test_page import page_json
from viz.test_site_map import BESIDE, WALL_AT, page_cell, write_house_map

CHROMIUM, DRIVER = Path("/usr/bin/chromium"), Path("/usr/bin/chromedriver")
FLAGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
         "--disable-background-networking", "--disable-component-update", "--disable-sync",
         "--window-size=1200,1400"]

pytestmark = pytest.mark.skipif(not (CHROMIUM.exists() and DRIVER.exists()),
                                reason="needs Debian's chromium and chromium-driver "
                                       "(apt-get install -y chromium chromium-driver)")


@pytest.fixture(scope="module")
def browser() -> Iterator[Any]:
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    profile = tempfile.mkdtemp(prefix="onsite-chromium-")
    options = webdriver.ChromeOptions()
    options.binary_location = str(CHROMIUM)
    for flag in [*FLAGS, f"--user-data-dir={profile}"]:
        options.add_argument(flag)
    options.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    driver = webdriver.Chrome(service=Service(str(DRIVER)), options=options)
    yield driver
    driver.quit()
    shutil.rmtree(profile, ignore_errors=True)


def _open(browser: Any, uri: str) -> Any:
    """The browser showing ``uri`` (loaded once: a page keeps its state from test to test)."""
    if browser.current_url != uri:
        browser.get(uri)
    return browser


@pytest.fixture(scope="module")
def page_uri(halted_replay: Replay, tmp_path_factory: pytest.TempPathFactory) -> str:
    return write_page(halted_replay, tmp_path_factory.mktemp("page") / "run.html").resolve().as_uri()


@pytest.fixture
def page(browser: Any, page_uri: str) -> Any:
    """The page of a run on two floors where robot1 halts."""
    return _open(browser, page_uri)


def _count(driver: Any, css: str) -> int:
    return int(driver.execute_script("return document.querySelectorAll(arguments[0]).length", css))


def _set_time(driver: Any, t: float) -> None:
    driver.execute_script("const s = document.getElementById('time'); s.value = arguments[0];"
                          "s.dispatchEvent(new Event('input'));", t)


def _robot_at(driver: Any, robot: str) -> str:
    return str(driver.execute_script(
        "return document.querySelector(`#plan .robot[data-robot='${arguments[0]}']`)"
        ".getAttribute('transform')", robot))


def test_loads_without_console_errors(page: Any) -> None:
    errors = [e for e in page.get_log("browser") if e["level"] in ("SEVERE", "ERROR")]
    assert errors == []
    assert page.find_element("id", "instruction").text == "Could you please find an apple and a banana?"


def test_draws_every_room_robot_and_skill_call(page: Any, halted_replay: Replay) -> None:
    run = halted_replay.run
    assert _count(page, "#plan .room") == len(halted_replay.plan.rooms)
    assert _count(page, "#plan .door") == len(halted_replay.plan.doors)
    assert _count(page, "#plan .robot") == len(run.robots)
    assert _count(page, "#timeline .bar") == sum(len(t.steps) for t in run.robots.values())
    assert _count(page, "#timeline .bar.failed") == sum(
        s.outcome.value == "failed" for t in run.robots.values() for s in t.steps)
    assert _count(page, "#timeline .realloc") == len(run.reallocations) == 1
    assert _count(page, "#timeline .halt") == len(run.halted) == 1
    assert _count(page, "#allocation tbody tr") == len(run.subtasks)
    assert _count(page, "table.heatmap") == len(halted_replay.knowledge)


def test_moving_the_slider_moves_the_robots(page: Any, halted_replay: Replay) -> None:
    trace = halted_replay.run.robots["robot2"]
    nav = next(s for s in trace.steps if s.skill == "navigation" and s.outcome.value == "succeeded")
    _set_time(page, 0.0)
    before = _robot_at(page, "robot2")
    _set_time(page, (nav.start + nav.end) / 2)
    halfway = _robot_at(page, "robot2")
    assert f"step {nav.step}: navigation({nav.argument})" in page.find_element("id", "status").text
    _set_time(page, nav.end)
    assert len({before, halfway, _robot_at(page, "robot2")}) == 3


def test_play_runs_the_clock_and_a_bar_click_jumps_to_its_step(page: Any, halted_replay: Replay) -> None:
    from selenium.webdriver.support.ui import WebDriverWait

    _set_time(page, 0.0)
    page.find_element("id", "play").click()
    WebDriverWait(page, 20).until(lambda d: float(d.find_element("id", "time").get_attribute("value")) > 0)
    page.find_element("id", "play").click()  # pause
    step = halted_replay.run.robots["robot1"].steps[2]
    page.execute_script("document.querySelector(`#timeline .bar[data-robot='robot1'][data-step='3']`)"
                        ".dispatchEvent(new MouseEvent('click', {bubbles: true}))")
    assert float(page.find_element("id", "time").get_attribute("value")) == pytest.approx(step.start, abs=0.1)
    assert f"step {step.step}: {step.skill}({step.argument}), {step.outcome.value} at {step.end:.1f} s" \
        in page.find_element("id", "status").text


def test_heat_layer_follows_the_chosen_object(page: Any, halted_replay: Replay) -> None:
    from selenium.webdriver.support.ui import Select

    k2 = halted_replay.knowledge["robot2"]
    assert _count(page, "#heat .heat") == len(k2.places)  # banana: only robot2 has seen it
    Select(page.find_element("id", "object")).select_by_value("apple")
    assert _count(page, "#heat .heat") == len(halted_replay.knowledge["robot1"].places)
    Select(page.find_element("id", "object")).select_by_value("")
    assert _count(page, "#heat .heat") == 0


def test_screenshot(page: Any, tmp_path: Path) -> None:
    _set_time(page, 30.0)
    shot = tmp_path / "replay.png"
    assert page.save_screenshot(str(shot))
    assert shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


LABELS = """
const box = e => { const r = e.getBoundingClientRect(); return [r.left, r.top, r.right, r.bottom]; };
const labels = [...document.querySelectorAll(`#${arguments[0]} text`)]
  .filter(t => t.textContent.trim() && getComputedStyle(t).visibility !== 'hidden')
  .map(t => ({text: t.textContent, cls: t.getAttribute('class'), room: t.dataset.room, box: box(t)}))
  .filter(l => l.box[2] > l.box[0] && l.box[3] > l.box[1]);
return {plan: box(document.getElementById(arguments[0])), labels};
"""


BARS = """
return [...document.querySelectorAll('#timeline .bar')].map(e => {
  const r = e.getBoundingClientRect(); return [r.left, r.top, r.right, r.bottom]; });
"""


def _labels(driver: Any, svg: str = "plan") -> tuple[list[float], list[dict[str, Any]]]:
    """The box of the SVG ``svg`` (the plan, the timeline) and of each of its visible text
    labels, on the screen (px)."""
    found = driver.execute_script(LABELS, svg)
    return found["plan"], found["labels"]


def _overlap(a: list[float], b: list[float]) -> float:
    """How far two boxes intersect: the smaller of the widths and heights they share (px)."""
    return min(min(a[2], b[2]) - max(a[0], b[0]), min(a[3], b[3]) - max(a[1], b[1]))


@pytest.fixture(scope="module")
def shared_uri(tmp_path_factory: pytest.TempPathFactory) -> str:
    return write_page(shared_replay(), tmp_path_factory.mktemp("shared") / "run.html").resolve().as_uri()


@pytest.fixture
def shared(browser: Any, shared_uri: str) -> Any:
    """The page of a run where robots share rooms and robot1 halts (see viz/shared_home.py)."""
    return _open(browser, shared_uri)


def _moments() -> dict[str, float]:
    """Times to look at: the start, robot1 just halted, robot2 beside the scout, the end."""
    run = shared_run()
    back = next(s for s in run.robots["robot2"].steps if s.argument == "entrance")
    return {"start": 0.0, "halted": run.robots["robot1"].end + 0.5, "shared": back.end + 1.0,
            "end": shared_replay().end}


def _labels_apart_and_on_the_plan(driver: Any, rooms: int, moment: str, shot: Path) -> None:
    """At the page's current time: a screenshot, no two text labels overlapping by more than
    1 px, every label inside the plan."""
    assert driver.find_element("id", "plan").screenshot(str(shot))
    plan, labels = _labels(driver)
    assert len(labels) >= rooms
    for a, b in combinations(labels, 2):
        assert _overlap(a["box"], b["box"]) <= 1.0, (moment, a, b)
    for lab in labels:
        x0, y0, x1, y1 = lab["box"]
        assert plan[0] - 1 <= x0 and x1 <= plan[2] + 1 and plan[1] - 1 <= y0 and y1 <= plan[3] + 1, \
            (moment, lab, plan)


@pytest.mark.parametrize("moment", list(_moments()))
def test_no_two_labels_overlap_and_all_lie_on_the_plan(shared: Any, moment: str,
                                                       tmp_path: Path) -> None:
    _set_time(shared, _moments()[moment])
    _labels_apart_and_on_the_plan(shared, len(shared_replay().plan.rooms), moment,
                                  tmp_path / f"{moment}.png")


def test_labels_stay_apart_on_two_floors_too(page: Any, halted_replay: Replay, tmp_path: Path) -> None:
    from selenium.webdriver.support.ui import Select

    Select(page.find_element("id", "object")).select_by_value("apple")
    for t in (0.0, halted_replay.run.robots["robot1"].end, halted_replay.end):
        _set_time(page, t)
        _labels_apart_and_on_the_plan(page, len(halted_replay.plan.rooms), f"t={t}", tmp_path / "shot.png")


def test_room_names_stay_inside_their_rooms(shared: Any) -> None:
    rooms = shared.execute_script(
        "return Object.fromEntries([...document.querySelectorAll('#plan .room')].map(p => {"
        "const r = p.getBoundingClientRect();"
        "return [p.dataset.room, [r.left, r.top, r.right, r.bottom]]; }))")
    names = [lab for lab in _labels(shared)[1] if (lab["cls"] or "").endswith("room-label")]
    assert len(names) == len(rooms)
    for lab in names:
        room = rooms[lab["room"]]
        x0, y0, x1, y1 = lab["box"]
        assert room[0] <= x0 and x1 <= room[2] and room[1] <= y0 and y1 <= room[3], (lab, room)


def test_every_robots_heat_value_in_a_shared_room_is_shown(shared: Any) -> None:
    _set_time(shared, 0.0)
    heat = [lab["text"] for lab in _labels(shared)[1] if (lab["cls"] or "").endswith("heat-label")]
    assert "robot1 0.83" in heat and "robot2 0.86" in heat  # both robots know the kitchen
    assert len(heat) == _count(shared, "#heat .heat")


def test_a_halted_robot_is_marked_from_the_time_it_halted(shared: Any) -> None:
    when = shared_run().robots["robot1"].end
    marked = "return document.querySelector(`#plan .robot[data-robot='robot1']`).classList.contains('halted')"
    _set_time(shared, when - 0.5)
    assert not shared.execute_script(marked)
    assert not any(lab["text"].startswith("halted") for lab in _labels(shared)[1])
    _set_time(shared, when)
    assert shared.execute_script(marked)
    assert "halted: emergency stop" in [lab["text"] for lab in _labels(shared)[1]]
    assert "robot1\nhalted: emergency stop" in shared.find_element("id", "status").text


def test_the_timelines_labels_stay_apart(browser: Any, shared_uri: str, page_uri: str) -> None:
    """Lane names, step names, reallocation marks and the axis: no two overlap, and no mark's
    label lies on a step (the marks' labels have a band of their own above the lanes)."""
    for uri in (shared_uri, page_uri):
        driver = _open(browser, uri)
        _, labels = _labels(driver, "timeline")
        assert any(lab["cls"] == "mark-label" for lab in labels)  # the runs reallocate
        for a, b in combinations(labels, 2):
            assert _overlap(a["box"], b["box"]) <= 1.0, (a, b)
        bars = driver.execute_script(BARS)
        for mark in (lab for lab in labels if lab["cls"] == "mark-label"):
            assert all(_overlap(mark["box"], bar) <= 1.0 for bar in bars), mark  # not on a step


def test_the_header_names_the_clock_of_the_makespan(browser: Any, halted_replay: Replay,
                                                    page_uri: str, tmp_path: Path) -> None:
    """Simulated seconds for a simulated run, wall-clock seconds for a run on real robots."""
    shown = _open(browser, page_uri).find_element("id", "result").text
    assert shown.endswith(" s (simulated)"), shown
    wall = halted_replay.model_copy(update={"run": halted_replay.run.model_copy(
        update={"clock": "wall"})})
    browser.get(write_page(wall, tmp_path / "wall.html").resolve().as_uri())
    shown = browser.find_element("id", "result").text
    assert shown.endswith(" s (wall clock)"), shown


def test_the_map_lies_under_the_rooms_where_its_cells_are(browser: Any, run: RunResult,
                                                          house: Scenario, tables: KnowledgeSet,
                                                          tmp_path: Path) -> None:
    """The image the script placed, measured in the plan's units, puts the map's wall cell at
    its world coordinate; the rooms are drawn over it, see-through."""
    replay = build_replay(run, house.site, tables, grid=load_map(write_house_map(tmp_path)))
    path = write_page(replay, tmp_path / "map.html")
    browser.get(path.resolve().as_uri())
    assert [e for e in browser.get_log("browser") if e["level"] in ("SEVERE", "ERROR")] == []
    box = browser.execute_script("const b = document.querySelector('#map image').getBBox();"
                                 "return {x: b.x, y: b.y, width: b.width, height: b.height};")
    data = page_json(path.read_text())
    assert page_cell(data, *WALL_AT, box) == "occupied" and page_cell(data, *BESIDE, box) == "free"
    under = browser.execute_script(
        "const m = document.getElementById('map'), r = document.querySelector('#plan .room');"
        "return [m.compareDocumentPosition(r) & Node.DOCUMENT_POSITION_FOLLOWING,"
        "getComputedStyle(r).fillOpacity];")
    assert under[0] and float(under[1]) < 1.0
    assert browser.find_element("id", "map-legend").text.startswith("Map house.yaml: free")
