"""The shared service stopped cleanly (SIGTERM) mid-task and started again: the task is queued
again and its fleet stopped; the service starts a fresh fleet and runs the task from the start.
Every other test of the shared service makes its own world's facts, so a fresh world is fine."""

from __future__ import annotations

from served import Served, wait_for


def test_a_service_stopped_cleanly_queues_its_running_task_again_and_stops_its_fleet(
        service: Served) -> None:
    task = service.submit("Find the treatments.")  # robot2
    wait_for("the task running", lambda: service.task(task)["state"] == "running", 60)
    service.stop()
    assert service.proc is not None and service.proc.returncode == 0, service.log()
    assert not (service.root / "cache" / "fleet" / f"{service.name}.json").exists()  # stopped
    service.start()
    ended = service.ended(task, timeout=120)
    assert ended["state"] == "succeeded", ended["reason"]
    world = service.client().call("GET", "/v1/world")  # a fresh world: this task's calls alone
    steps = sum(len(r["steps"]) for r in ended["result"]["robots"].values())
    assert sum(world["calls"].values()) == sum(world["applied"].values()) == steps
