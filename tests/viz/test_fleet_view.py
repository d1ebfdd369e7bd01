"""A fleet run (a world and two robot processes on loopback) seen live in Foxglove's WebSocket
protocol while it goes on, and its recording and replay page written from the run."""

from __future__ import annotations

import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from itertools import pairwise
from pathlib import Path
from typing import Any

import pytest

sys.path.insert(0, str(Path(__file__).parents[1] / "fleet"))

from fleetproc import LocalFleet, make_fleet

from onsite.knowledge_sets import paper_tables
from onsite.pipeline import RunResult
from onsite.scenario import load_scenario
from onsite.viz import build_replay, render_page
from onsite.viz.record import write_mcap
from viz.mcap_read import read_mcap
from viz.test_page import page_json
from viz.ws_client import Received, Subscribed, advertised, connect, free_port

DEMO = "Could you please find an apple and a banana?"
ROBOTS = ["robot1", "robot2"]
NS = 1_000_000_000
SVG_NS = "http://www.w3.org/2000/svg"
TOPICS = {"/run", "/floor_plan", "/robots", "/tf", "/carrying", "/log", "/allocation",
          *(f"/knowledge/{r}" for r in ROBOTS)}


@pytest.fixture(scope="module")
def fleet(tmp_path_factory: pytest.TempPathFactory) -> Iterator[LocalFleet]:
    """The paper house's world and both robots as processes; killed however the tests end."""
    live = make_fleet(tmp_path_factory.mktemp("vizfleet"), "viz")
    try:
        live.world()
        for robot in ROBOTS:
            live.robot(robot)
        live.wait(ROBOTS)
        yield live
    finally:
        live.stop()


def _run(fleet: LocalFleet, *extra: str) -> subprocess.Popen[str]:
    fleet.reset_world()
    args = [sys.executable, "-m", "onsite", "run", DEMO, "--planner", "grounded", "--fleet",
            "--connect", fleet.endpoint, "--fleet-name", fleet.name, "--wait-robots", ",".join(ROBOTS),
            "--json", *extra]
    return subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=fleet.env)


def _watch_until_finished(port: int) -> list[Received]:
    """Everything a client gets from subscribing until the run says it has finished."""
    ws = connect(port)
    try:
        client = Subscribed(ws, advertised(ws, len(TOPICS)))
        assert {c["topic"] for c in client.channels.values()} == TOPICS  # all advertised up front
        got: list[Received] = []
        end = time.monotonic() + 120
        while not (got and got[-1].topic == "/run" and got[-1].message["state"] == "finished"):
            assert time.monotonic() < end, f"the run did not finish; got {len(got)} messages"
            if (m := client.next()) is not None:
                got.append(m)
        return got
    finally:
        ws.close()


def _stderr_until(proc: subprocess.Popen[str], text: str) -> str:
    """The process's stderr up to the line that holds ``text`` (or its end)."""
    assert proc.stderr is not None
    said = ""
    while text not in said and (line := proc.stderr.readline()):
        said += line
    return said


def _is_step(m: Received) -> bool:
    return m.topic == "/log" and " step " in m.message.message


def test_a_live_client_gets_each_step_while_the_fleet_run_goes_on(fleet: LocalFleet) -> None:
    port = free_port()
    proc = _run(fleet, "--foxglove", "--foxglove-port", str(port), "--foxglove-wait", "60")
    try:
        got = _watch_until_finished(port)
        said = _stderr_until(proc, "still serving")
        proc.send_signal(signal.SIGINT)  # the live view serves on until Ctrl-C
        out, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 0, said + err
    assert f"serving the fleet run on ws://127.0.0.1:{port}" in said and "stopped" in err
    run = RunResult.model_validate_json(out)
    assert run.success and run.clock == "wall"
    states = [(i, m.message["state"]) for i, m in enumerate(got) if m.topic == "/run"]
    assert [s for _, s in states] == ["running", "finished"]
    steps = [(i, m) for i, m in enumerate(got) if _is_step(m)]
    # every step arrived after the plan and before the run ended ("finished" is the first
    # thing sent once the robots are done): it was streamed while the run went on
    assert all(states[0][0] < i < states[1][0] for i, _ in steps)
    assert len(steps) == sum(len(t.steps) for t in run.robots.values())
    assert [m.log_time for _, m in steps] == sorted(m.log_time for _, m in steps)  # as they ended
    for robot, trace in run.robots.items():
        mine = [m for _, m in steps if m.message.name == robot]
        assert [m.message.message.split(" succeeded")[0].split(" failed")[0] for m in mine] == \
               [f"{robot} step {s.step}: {s.skill.value}({s.argument})" for s in trace.steps]
        # log times are the steps' ends on one clock: the gaps are the run's own
        gaps = [round((b.log_time - a.log_time) / NS, 2) for a, b in pairwise(mine)]
        assert gaps == [round(b.end - a.end, 2) for a, b in pairwise(trace.steps)]
    assert got[states[1][0]].message["success"] is True


def test_the_fleet_run_writes_the_recording_and_page_that_view_makes_of_it(
        fleet: LocalFleet, tmp_path: Path) -> None:
    mcap, html = tmp_path / "fleet.mcap", tmp_path / "fleet.html"
    proc = _run(fleet, "--record", str(mcap), "--html", str(html))
    out, err = proc.communicate(timeout=120)
    assert proc.returncode == 0, err
    assert f"wrote {mcap}" in err and f"wrote {html}" in err
    run = RunResult.model_validate_json(out)
    messages, counts = read_mcap(mcap)
    assert run.started_at is not None  # the recording starts at the run's real start
    assert min(m.log_time for m in messages) == round(run.started_at * NS)
    for robot, trace in run.robots.items():  # one log per step at its end, in wall seconds of the run
        logs = [m for m in messages if m.topic == "/log" and m.message.name == robot
                and " step " in m.message.message]
        assert [m.log_time for m in logs] == [round((run.started_at + s.end) * NS) for s in trace.steps]
    (summary,) = [m.message for m in messages if m.topic == "/run"]
    assert summary["success"] and summary["knowledge"] == "reported by the robots"
    # the site and knowledge the robots reported draw what the scenario itself draws
    house = load_scenario("paper_house")
    replay = build_replay(run, house.site, paper_tables())
    again = tmp_path / "again.mcap"
    assert write_mcap(replay, again) == counts
    page = html.read_text()
    assert _rounded(page_json(page)) == _rounded(page_json(render_page(replay)))  # knowledge as sent: to 1e-9
    assert page.count("<script") == 2 and "http" not in page.replace(SVG_NS, "")  # still one offline file


def _rounded(value: Any) -> Any:
    if isinstance(value, float):
        return round(value, 9)
    if isinstance(value, dict):
        return {k: _rounded(v) for k, v in value.items()}
    if isinstance(value, list):
        return [_rounded(v) for v in value]
    return value
