"""The replay page, the MCAP recording and the run's JSON agree on what every robot holds at
every time, for every pinned run, runs with two-object loads and runs where a robot halts
under a load (it holds what it carried to the end; another robot takes its subtasks over)."""

from __future__ import annotations

import json
from bisect import bisect_right
from pathlib import Path
from typing import Any

import pytest

from onsite.core.skills import Skill, Status
from onsite.execution.trace import held_after
from onsite.knowledge_sets import resolve_knowledge
from onsite.pipeline import RunResult, run_simulated
from onsite.planning.planners.registry import make_planner
from onsite.scenario import load_scenario
from onsite.sim.faults import parse_faults
from onsite.viz import build_replay
from onsite.viz.page import page_data
from onsite.viz.record import write_mcap
from test_pinned_runs import CASES, PINS
from viz.mcap_read import read_mcap

NS = 1_000_000_000
Timeline = list[tuple[float, list[str]]]  # (from this time, objects held)


def _from_json(run: dict[str, Any], robot: str) -> Timeline:
    """Holdings read from the run's JSON: picks add their object, places remove what they list."""
    held: list[str] = []
    out: Timeline = [(0.0, [])]
    for s in run["robots"][robot]["steps"]:
        if s["outcome"] != "succeeded" or s["skill"] not in ("pick", "place"):
            continue
        if s["skill"] == "pick":
            held = [*held, s["argument"]]
        else:
            assert s["placed"], f"{robot} step {s['step']}: a place lists nothing it put down"
            held = [o for o in held if o not in s["placed"]]
        out.append((s["end"], held))
    return out


def _from_page(data: dict[str, Any], robot: str) -> Timeline:
    rb = next(r for r in data["robots"] if r["id"] == robot)
    return [(t, list(objs)) for t, objs in rb["carry"]]


def _from_mcap(path: Path, robot: str) -> Timeline:
    out: Timeline = [(0.0, [])]
    for m in read_mcap(path)[0]:
        if m.topic != "/carrying":
            continue
        ents = [e for e in m.message.entities if e.id == f"carry/{robot}"]
        gone = [d for d in m.message.deletions if d.id == f"carry/{robot}"]
        if ents:
            out.append((m.log_time / NS, ents[0].texts[0].text.split(", ")))
        elif gone:
            out.append((m.log_time / NS, []))
    return out


def _at(timeline: Timeline, t: float) -> list[str]:
    """What the timeline says is held at ``t`` (the last change at or before it)."""
    times = [tc for tc, _ in timeline]
    return sorted(timeline[max(bisect_right(times, t + 1e-6) - 1, 0)][1])


MULTI = {  # capacity-2 robots: a two-object load; a pick in the gather room before more search
    "two_object_loads": "Bring the kettle, the mug, the stapler, the bread and the umbrella",
    "pick_at_the_gather_room": "Bring the bread, the stapler, the pillow and the scissors.",
}


FAULTED = {  # robot2 (capacity 2) halts: holding two objects, after putting one of two down
    "halted_holding_two": (MULTI["two_object_loads"], "robot2:halt-at-step:7"),
    "halted_after_one_place": (MULTI["two_object_loads"], "robot2:halt-at-step:9"),
    "halted_after_a_pick": (MULTI["pick_at_the_gather_room"], "robot1:halt-after-pick"),
}


def _runs() -> dict[str, tuple[RunResult, str]]:
    pins = json.loads((PINS / "runs.json").read_text())
    out = {n: (RunResult.model_validate({**pins[n], "llm": {}, "events": []}), CASES[n][1])
           for n in CASES}
    sc = load_scenario("shared_floor_home")
    ks = resolve_knowledge("learned", sc, seed=0)
    for name, text in MULTI.items():
        out[name] = (run_simulated(text, sc, ks, make_planner("optimal", seed=0), seed=0),
                     "shared_floor_home")
    for name, (text, fault) in FAULTED.items():
        out[name] = (run_simulated(text, sc, ks, make_planner("optimal", seed=0), seed=0,
                                   faults=parse_faults([fault], sc)), "shared_floor_home")
    return out


RUNS = _runs()


@pytest.mark.parametrize("name", list(RUNS))
def test_page_mcap_and_json_agree_on_holdings(name: str, tmp_path: Path) -> None:
    run, scenario = RUNS[name]
    sc = load_scenario(scenario)
    replay = build_replay(run, sc.site, resolve_knowledge("learned", sc, seed=run.seed))
    write_mcap(replay, tmp_path / "run.mcap")
    raw, page = json.loads(run.model_dump_json()), page_data(replay)
    for robot in run.robots:
        sources = {"json": _from_json(raw, robot), "page": _from_page(page, robot),
                   "mcap": _from_mcap(tmp_path / "run.mcap", robot)}
        times = sorted({t for tl in sources.values() for t, _ in tl} | {run.makespan})
        for t in times:
            seen = {k: _at(tl, t) for k, tl in sources.items()}
            assert seen["json"] == seen["page"] == seen["mcap"], (robot, t, seen)


@pytest.mark.parametrize("name", list(FAULTED))
def test_a_halted_robot_holds_its_load_to_the_end_in_every_view(name: str, tmp_path: Path) -> None:
    run, scenario = RUNS[name]
    (halted,) = run.halted
    sc = load_scenario(scenario)
    replay = build_replay(run, sc.site, resolve_knowledge("learned", sc, seed=run.seed))
    write_mcap(replay, tmp_path / "run.mcap")
    held = held_after(run.robots[halted].steps)
    assert held and set(held) <= set(run.undelivered)  # what it carried was never delivered
    for timeline in (_from_page(page_data(replay), halted), _from_mcap(tmp_path / "run.mcap", halted)):
        assert _at(timeline, run.makespan) == sorted(held)


def test_one_halted_robot_holds_two_objects() -> None:
    run, _ = RUNS["halted_holding_two"]
    assert len(held_after(run.robots["robot2"].steps)) == 2 and run.halted == ["robot2"]


def test_some_robot_holds_two_objects_at_once() -> None:
    run, _ = RUNS["two_object_loads"]
    raw = json.loads(run.model_dump_json())
    assert max(len(held) for r in run.robots for _, held in _from_json(raw, r)) == 2


@pytest.mark.parametrize("name", list(MULTI))
def test_what_is_carried_is_put_down_in_one_visit(name: str) -> None:
    """No robot leaves its gather room still holding something (it would carry it on a detour)."""
    run, scenario = RUNS[name]
    sc = load_scenario(scenario)
    for robot, trace in run.robots.items():
        here, gather = sc.robots[robot].start, sc.zone_of(robot).gather
        for i, s in enumerate(trace.steps):
            if s.skill is Skill.NAVIGATION and s.outcome is Status.SUCCEEDED:
                held = held_after(trace.steps[:i])
                assert here != gather or not held, \
                    f"{robot} left {gather} holding {held} (step {s.step})"
                here = s.argument
    assert set(run.delivered) == {st.object for st in run.subtasks}
