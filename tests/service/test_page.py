"""The service's page in a real headless Chromium: submit from the page and watch the task
finish, cancel a waiting task with its button, reload and see the same state."""

from __future__ import annotations

from typing import Any

import pytest
from served import Served, wait_for

from viz.test_page_browser import CHROMIUM, DRIVER, browser  # the replay page's headless Chromium

__all__ = ["browser"]
pytestmark = pytest.mark.skipif(not (CHROMIUM.exists() and DRIVER.exists()),
                                reason="needs Debian's chromium and chromium-driver "
                                       "(apt-get install -y chromium chromium-driver)")


def _state(driver: Any, task: int) -> str:
    return str(driver.execute_script(
        "const r = document.getElementById('task-' + arguments[0]); return r ? r.dataset.state : ''",
        task))


def _rows(driver: Any) -> dict[int, str]:
    found = driver.execute_script(
        "return [...document.querySelectorAll('#tasks tr')].map(r => [r.id, r.dataset.state])")
    return {int(i.removeprefix("task-")): s for i, s in found}


def test_the_page_submits_follows_cancels_and_keeps_its_state_over_a_reload(
        service: Served, browser: Any) -> None:
    browser.get(f"{service.url}/#token={service.token}")
    wait_for("the robots on the page", lambda: browser.execute_script(
        "return document.querySelectorAll('#robots tr').length") == 2, 30)
    box = browser.find_element("id", "instruction")
    box.send_keys("Find the sheep doll.")
    browser.find_element("id", "send").click()
    mine = wait_for("the submitted task", lambda: [t["id"] for t in service.client().call(
        "GET", "/v1/tasks") if t["instruction"] == "Find the sheep doll."], 30)[0]
    wait_for("the task to finish on the page", lambda: _state(browser, mine) == "succeeded", 60)
    browser.execute_script("document.querySelector('#task-' + arguments[0] + ' .replay').click()", mine)
    wait_for("its replay", lambda: browser.execute_script(
        "const f = document.getElementById('replay'); const d = f.contentDocument;"
        "return !f.hidden && d && d.getElementById('instruction') ? d.getElementById('instruction')"
        ".textContent : ''") == "Find the sheep doll.", 30)
    busy = service.submit("Find the penguin doll, the pitcher base and the tooth paste.")
    waiting = service.submit("Find the pudding box.")  # robot1 too: waits behind
    wait_for("the waiting task's cancel button", lambda: browser.execute_script(
        "return !!document.querySelector('#task-' + arguments[0] + ' .cancel')", waiting), 30)
    browser.execute_script("document.querySelector('#task-' + arguments[0] + ' .cancel').click()",
                           waiting)
    wait_for("the cancelled task on the page", lambda: _state(browser, waiting) == "cancelled", 30)
    service.ended(busy)
    wait_for("the page to catch up", lambda: _state(browser, busy) == "succeeded", 30)
    before = _rows(browser)
    browser.refresh()
    wait_for("the tasks after the reload", lambda: _rows(browser) == before, 30)
    assert {t["id"]: t["state"] for t in service.client().call("GET", "/v1/tasks")} == before
    errors = [e for e in browser.get_log("browser") if e["level"] in ("SEVERE", "ERROR")]
    assert errors == []
