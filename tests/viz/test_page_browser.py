"""The replay page in a real headless Chromium, as a person would see it."""

from __future__ import annotations

import shutil
import tempfile
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from onsite.viz import Replay, write_page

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


@pytest.fixture(scope="module")
def page(browser: Any, halted_replay: Replay, tmp_path_factory: pytest.TempPathFactory) -> Any:
    path = write_page(halted_replay, tmp_path_factory.mktemp("page") / "run.html")
    browser.get(path.resolve().as_uri())
    return browser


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
    assert _count(page, "#heat polygon") == len(k2.places)  # banana: only robot2 has seen it
    Select(page.find_element("id", "object")).select_by_value("apple")
    assert _count(page, "#heat polygon") == len(halted_replay.knowledge["robot1"].places)
    Select(page.find_element("id", "object")).select_by_value("")
    assert _count(page, "#heat polygon") == 0


def test_screenshot(page: Any, tmp_path: Path) -> None:
    _set_time(page, 30.0)
    shot = tmp_path / "replay.png"
    assert page.save_screenshot(str(shot))
    assert shot.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
