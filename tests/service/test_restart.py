"""The service killed mid-task and started again (time scale 0.1, so a task outlasts the kill):
the tasks in flight resume with every skill exactly once, the queued one runs, the finished one
is still listed; a running task cancelled stops on its robots; a robot killed mid-task has its
object's fate reported."""

from __future__ import annotations

import json
import os
import signal
from collections.abc import Iterator
from typing import Any

import pytest
from served import APPLE, BANANA, Served, wait_for


@pytest.fixture(scope="module")
def slow(tmp_path_factory: pytest.TempPathFactory) -> Iterator[Served]:
    root = tmp_path_factory.mktemp("slow")
    (root / "seen").mkdir()
    served = Served(root, "r" + root.name.replace("_", "")[-10:], 0.1,
                    ("--record-observations", str(root / "seen" / "obs.jsonl")))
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
    calls, applied = _counts(slow)
    cup, apple = slow.submit("Find the cup."), slow.submit(APPLE)  # robot2, robot1
    banana, orange = slow.submit(BANANA), slow.submit("Find the orange.")  # each behind one
    finished = slow.ended(cup, timeout=90)
    wait_for("the banana mid-run", lambda: _running_with_steps(slow, banana), 60)
    slow.kill()
    slow.start()
    ended = [slow.ended(t, timeout=120) for t in (apple, banana, orange)]
    assert [t["state"] for t in ended] == ["succeeded"] * 3, [t["reason"] for t in ended]
    assert ended[0]["finished"] <= ended[2]["started"]  # robot1's tasks one after the other
    listed = {t["id"]: t["state"] for t in slow.client().call("GET", "/v1/tasks")}
    assert listed[cup] == finished["state"] == "succeeded"
    calls_after, applied_after = _counts(slow)
    ran = sum(_steps(t) for t in [finished, *ended])
    assert calls_after - calls == applied_after - applied == ran  # none ran twice, none lost
    assert (slow.root / "seen" / "obs.robot1.jsonl").stat().st_size > 0  # what they saw, opted in


def test_a_running_task_cancelled_stops_on_its_robots(slow: Served) -> None:
    task = slow.submit("Find the coffee.")
    wait_for("the task mid-run", lambda: _running_with_steps(slow, task), 60)
    live = slow.html(f"/v1/tasks/{task}/replay")  # the replay page of its steps so far
    assert "Find the coffee." in live and "in progress" in live
    slow.client().call("POST", f"/v1/tasks/{task}/cancel")
    ended = slow.ended(task)
    assert ended["state"] == "cancelled" and "cancelled by a request" in ended["reason"]
    assert [f["object"] for f in ended["fates"]] == ["coffee"]
    robots = slow.client().call("GET", "/v1/robots")
    assert all(r["task"] is None for r in robots)


def test_a_robot_killed_mid_task_has_its_objects_fates_reported(slow: Served) -> None:
    """Last in the module: robot1 is gone for good afterwards."""
    state = json.loads((slow.root / "cache" / "fleet" / f"{slow.name}.json").read_text())
    robot1 = next(p["pid"] for p in state["processes"] if p["role"] == "robot1")
    task = slow.submit("Find the tooth paste.")  # robot1's alone: no other robot of the task
    wait_for("robot1 mid-task", lambda: any(s["robot"] == "robot1" for s in slow.task(task)["steps"]), 60)
    os.kill(robot1, signal.SIGKILL)
    ended = slow.ended(task, timeout=120)
    assert ended["state"] == "failed" and ended["result"]["halted"] == ["robot1"]
    (fate,) = ended["fates"]
    assert fate["object"] == "tooth_paste" and fate["fate"] in ("held", "in_room") and fate["source"]
    assert "tooth_paste" in ended["reason"]
    robots = {r["robot"]: r["live"] for r in slow.client().call("GET", "/v1/robots")}
    assert robots == {"robot1": False, "robot2": True}
