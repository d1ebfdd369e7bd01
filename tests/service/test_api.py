"""The service's API against a real `onsite serve` and its fleet, over real HTTP: submit, list,
show, cancel, refusals, concurrency on disjoint robots and none on a shared one, the token, bad
requests."""

from __future__ import annotations

import json
import urllib.request
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest
from served import APPLE, Served

from onsite.errors import UsageError


def overlap(a: dict[str, float], b: dict[str, float]) -> bool:
    return a["started"] < b["finished"] and b["started"] < a["finished"]


def test_a_task_is_planned_run_and_shown_with_its_plan_steps_and_fates(service: Served) -> None:
    task = service.ended(service.submit(APPLE))
    assert task["state"] == "succeeded", task["reason"]
    assert task["plan"]["allocation"]["s1"]["robot"] == "robot1"
    assert task["plan"]["allocation"]["s1"]["reason"]
    assert [s["step"]["skill"] for s in task["steps"]][-1] == "place"
    assert [(f["object"], f["fate"]) for f in task["fates"]] == [("apple", "delivered")]
    assert task["submitted"] <= task["planned"] <= task["started"] <= task["finished"]
    listed = service.client().call("GET", "/v1/tasks?state=succeeded")
    assert task["id"] in [t["id"] for t in listed] and "steps" not in listed[0]
    world = service.client().call("GET", "/v1/world")
    assert "apple" in world["delivered"]


def test_disjoint_robots_run_concurrently_and_a_shared_robot_runs_one_task_at_a_time(
        service: Served) -> None:
    ids = [service.submit("Find the banana and the body sponge."), service.submit("Find the orange."),
           service.submit("Find the bowl.")]
    banana, orange, bowl = (service.ended(i) for i in ids)
    assert [t["state"] for t in (banana, orange, bowl)] == ["succeeded"] * 3
    assert banana["robots"] == ["robot2"] and orange["robots"] == bowl["robots"] == ["robot1"]
    assert overlap(banana, orange)  # robot2 and robot1 at once
    assert not overlap(orange, bowl) and orange["finished"] <= bowl["started"]


def test_a_task_that_cannot_be_done_is_refused_with_the_reason(service: Served) -> None:
    unknown = service.ended(service.submit("Bring me a unicorn."))
    assert unknown["state"] == "refused" and "unicorn" in unknown["reason"]
    service.ended(service.submit("Find the plate."))
    again = service.ended(service.submit("Find the plate."))
    assert again["state"] == "refused" and "already delivered" in again["reason"]


def test_a_queued_task_is_cancelled_and_an_ended_one_cannot_be(service: Served) -> None:
    first = service.submit("Find the coffee.")
    second = service.submit("Find the muscat.")  # robot1 too: it waits for the first
    cancelled = service.client().call("POST", f"/v1/tasks/{second}/cancel")
    assert cancelled["state"] in ("cancelled", "planning", "queued")
    assert service.ended(second)["state"] == "cancelled"
    assert service.ended(first)["state"] == "succeeded"
    with pytest.raises(UsageError, match=r"409.*already ended"):
        service.client().call("POST", f"/v1/tasks/{first}/cancel")


def test_every_request_but_health_needs_the_token(service: Served) -> None:
    assert service.anonymous().call("GET", "/v1/health")["status"] == "ok"
    for token in ("", "wrong"):
        with pytest.raises(UsageError, match=r"401.*bearer token"):
            service.anonymous(token).call("GET", "/v1/tasks")
        with pytest.raises(UsageError, match="401"):
            service.anonymous(token).call("POST", "/v1/tasks", {"instruction": APPLE})
    assert isinstance(service.client().call("GET", "/v1/robots"), list)


@pytest.mark.parametrize(("body", "status", "says"), [
    ({"instruction": ""}, 422, "instruction"),
    ({"instruction": "   "}, 422, "the instruction is empty"),
    ({"instruction": "find \ud800 an apple"}, 422, "unicode string"),
    ({"instruction": "x" * 2001}, 422, "instruction"),
    ({"instruction": APPLE, "planner": "nonesuch"}, 422, "unknown planner"),
    ({"instruction": APPLE, "priority": 1000}, 422, "priority"),
    ({"instruction": APPLE, "colour": "red"}, 422, "colour"),
    ({"task": APPLE}, 422, "instruction"),
])
def test_a_bad_submission_is_a_4xx_saying_what_to_fix(service: Served, body: dict[str, object],
                                                      status: int, says: str) -> None:
    with pytest.raises(UsageError, match=f"{status}.*{says}"):
        service.client().call("POST", "/v1/tasks", body)


def _raw(service: Served, method: str, path: str, data: bytes) -> tuple[int, dict[str, str]]:
    request = urllib.request.Request(service.url + path, data=data, method=method, headers={
        "Authorization": f"Bearer {service.token}", "Content-Type": "application/json"})
    try:
        with urllib.request.urlopen(request, timeout=10) as answer:
            return answer.status, json.loads(answer.read())
    except urllib.error.HTTPError as err:
        return err.code, json.loads(err.read())


@pytest.mark.parametrize(("path", "data", "status", "says"), [
    ("/v1/tasks", b"{not json", 422, "JSON"),
    ("/v1/tasks", b'"find an apple"', 422, "JSON object"),
    ("/v1/tasks", b'{"instruction": "' + b"x" * 20_000 + b'"}', 413, "over 16384 bytes"),
    ("/v1/tasks/99999", b"", 404, "no task 99999"),
    ("/v1/tasks/99999999999999999999999", b"", 422, "task_id"),
    ("/v1/tasks/0/replay", b"", 422, "task_id"),
    ("/v1/tasks/abc/cancel", b"", 422, "task_id"),
    ("/v1/tasks?state=lost", b"", 422, "unknown state"),
    ("/v2/tasks", b"", 404, "GET /v2/tasks: not found; the API's paths"),
    ("/v1/health", b"{}", 405, "POST /v1/health: method not allowed"),
])
def test_every_bad_request_is_a_json_error(service: Served, path: str, data: bytes, status: int,
                                           says: str) -> None:
    method = "POST" if data or path.endswith("cancel") else "GET"
    code, body = _raw(service, method, path, data or (b"" if method == "POST" else None))  # type: ignore[arg-type]
    assert code == status and says in body["error"]


def test_the_openapi_schema_is_served_with_versioned_paths(service: Served) -> None:
    schema = service.anonymous().call("GET", "/v1/openapi.json")
    assert {"/v1/tasks", "/v1/tasks/{task_id}", "/v1/tasks/{task_id}/cancel", "/v1/robots",
            "/v1/events", "/v1/health"} <= set(schema["paths"])


def test_the_event_stream_tells_of_a_task_and_its_steps(service: Served) -> None:
    events = service.client().events()
    task = service.submit("Find the towel.")
    seen: list[dict[str, object]] = []
    for event in events:
        if task in (event.get("id"), event.get("task")):
            seen.append(event)
        if event.get("event") == "task" and event.get("id") == task and event["state"] in (
                "succeeded", "partly", "failed"):
            break
    kinds = {(e["event"], e.get("state") or e.get("phase")) for e in seen}
    assert {("task", "planning"), ("task", "running"), ("step", "started"),
            ("step", "finished"), ("task", "succeeded")} <= kinds


def _rss_mb(pid: int) -> float:
    status = Path(f"/proc/{pid}/status").read_text()
    return int(next(line for line in status.splitlines() if line.startswith("VmRSS:")).split()[1]) / 1024


def test_many_tasks_from_many_clients_all_end_none_lost_or_run_twice(service: Served) -> None:
    """40 tasks from 10 clients at once, ten asking for each of four objects: each object is
    fetched once, every other request refused saying why; every id distinct, every task ended."""
    asked = [f"Find the {o}." for o in ("car toy", "chips bag", "cracker box", "pig doll")] * 10
    with ThreadPoolExecutor(10) as pool:
        ids = list(pool.map(service.submit, asked))
    assert len(set(ids)) == len(ids) == 40
    ended = [service.ended(i, timeout=120) for i in ids]
    states = [t["state"] for t in ended]
    assert states.count("succeeded") == 4 and states.count("refused") == 36
    assert all(("already delivered" in t["reason"] or "being fetched by task" in t["reason"])
               for t in ended if t["state"] == "refused")
    delivered = [f["object"] for t in ended for f in t["fates"] if f["fate"] == "delivered"]
    assert sorted(delivered) == ["car_toy", "chips_bag", "cracker_box", "pig_doll"]
    assert service.proc is not None and _rss_mb(service.proc.pid) < 1000


def test_a_higher_priority_task_runs_first_among_those_waiting(service: Served) -> None:
    busy = service.submit("Find the airplane toy and the bath slipper.")  # robot2, a while
    low = service.submit("Find the cup.")
    high = service.submit("Find the truck toy.", priority=50)  # robot2 too, asked last
    tasks = [service.ended(t) for t in (busy, low, high)]
    assert [t["state"] for t in tasks] == ["succeeded"] * 3
    assert tasks[0]["finished"] <= tasks[2]["started"] and tasks[2]["finished"] <= tasks[1]["started"]
