"""The service killed mid-task and started again (time scale 0.1, so a task outlasts the kill):
the tasks in flight resume with every skill exactly once, the queued one runs, the finished one
is still listed; and a running task cancelled stops on its robots."""

from __future__ import annotations

from collections.abc import Iterator
from typing import Any

import pytest
from served import APPLE, BANANA, Served, wait_for


@pytest.fixture(scope="module")
def slow(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Served]:
    root = tmp_path_factory.mktemp("slow")
    served = Served(root, "r" + root.name.replace("_", "")[-10:], 0.1)
    try:
        yield served.start()
    finally:
        served.stop()


def _counts(served: Served) -> tuple[int, int]:
    world = served.client().call("GET", "/v1/world")
    return sum(world["calls"].values()), sum(world["applied"].values())


def _steps(task: dict[str, Any]) -> int:
    return sum(len(r["steps"]) for r in task["result"]["robots"].values())


def _running_with_steps(served: Served, task_id: int) -> bool:
    task = served.task(task_id)
    return task["state"] == "running" and len(task["steps"]) >= 1


def test_a_service_killed_mid_task_resumes_its_tasks_running_every_skill_once(slow: Served) -> None:
    finished = slow.ended(slow.submit("Find the bowl."), timeout=90)
    calls, applied = _counts(slow)
    apple, banana = slow.submit(APPLE), slow.submit(BANANA)
    queued = slow.submit("Find the orange.")  # robot1, behind the apple
    wait_for("both tasks mid-run", lambda: _running_with_steps(slow, apple)
             and _running_with_steps(slow, banana), 60)
    slow.kill()
    slow.start()
    ended = [slow.ended(t, timeout=120) for t in (apple, banana, queued)]
    assert [t["state"] for t in ended] == ["succeeded"] * 3, [t["reason"] for t in ended]
    assert ended[0]["reason"] and ended[0]["started"] < ended[2]["started"]
    listed = {t["id"]: t["state"] for t in slow.client().call("GET", "/v1/tasks")}
    assert listed[finished["id"]] == "succeeded"
    calls_after, applied_after = _counts(slow)
    ran = sum(_steps(t) for t in ended)
    assert calls_after - calls == applied_after - applied == ran  # none ran twice, none lost


def test_a_running_task_cancelled_stops_on_its_robots(slow: Served) -> None:
    task = slow.submit("Find the coffee.")
    wait_for("the task mid-run", lambda: _running_with_steps(slow, task), 60)
    slow.client().call("POST", f"/v1/tasks/{task}/cancel")
    ended = slow.ended(task)
    assert ended["state"] == "cancelled" and "cancelled by a request" in ended["reason"]
    assert [f["object"] for f in ended["fates"]] == ["coffee"]
    robots = slow.client().call("GET", "/v1/robots")
    assert all(r["task"] is None for r in robots)
