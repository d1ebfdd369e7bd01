"""The one-file HTML replay page: the replay as plain JSON inside an inline template."""

from __future__ import annotations

from collections.abc import Iterator
from importlib import resources
from pathlib import Path

import jinja2

from onsite.core.documents import JsonObject
from onsite.execution.trace import RobotTrace
from onsite.viz.files import write_view
from onsite.viz.palette import palette, robot_colour
from onsite.viz.replay import Replay
from onsite.viz.site_map import page_map, union

TEMPLATE = "replay.html.j2"
MAX_TICKS = 12
"""Most labelled times on the timeline, however long the run."""


HALT_PREFIX = "robot halted: "


def halt(trace: RobotTrace | None) -> JsonObject:
    """Whether and when a robot halted (the end of its last step) and why, said briefly."""
    if trace is None or not trace.halted:
        return {"halted": False, "halt_time": None, "halt_reason": None, "halt_said": None}
    reason = trace.halt_reason or ""
    said = reason[len(HALT_PREFIX):] if reason.lower().startswith(HALT_PREFIX) else reason
    return {"halted": True, "halt_time": trace.end, "halt_reason": trace.halt_reason,
            "halt_said": said or "no reason given"}


def _robots(replay: Replay) -> list[JsonObject]:
    out = []
    for i, (robot, spec) in enumerate(replay.plan.robots.items()):
        trace = replay.run.robots.get(robot)
        out.append({
            "id": robot, "zone": spec.zone, "colour": robot_colour(i),
            "frames": [[k.t, k.x, k.y] for k in replay.tracks.get(robot, [])]
            or [[0.0, *replay.plan.spot(robot, spec.start)]],  # a robot the run does not list
            "carry": [[c.t, c.objects] for c in replay.carrying.get(robot, [])],
            "steps": [s.model_dump(mode="json") for s in trace.steps] if trace else [],
            **halt(trace),
        })
    return out


def _allocation(replay: Replay) -> list[JsonObject]:
    run = replay.run
    rows = []
    for st in run.subtasks:
        a = run.allocation.get(st.id)
        first = run.initial_allocation.get(st.id, a)
        rows.append({"subtask": st.id, "object": st.object, "inferred": st.inferred,
                     "robot": a.robot if a else None, "reason": a.reason if a else "not allocated",
                     "scores": a.scores if a else {}, "initial": first.robot if first else None})
    return rows


def _knowledge(replay: Replay) -> list[JsonObject]:
    wanted = [st.object for st in replay.run.subtasks]
    out = []
    for robot, k in replay.knowledge.items():
        places = k.place_names()
        order = sorted(k.objects, key=lambda o: (o not in wanted, -k.objects[o].marginal, o))
        rows = [{"object": o, "marginal": k.objects[o].marginal, "wanted": o in wanted,
                 "cells": [k.objects[o].presence.get(p, 0.0) for p in places]} for o in order]
        out.append({"robot": robot, "places": places, "rooms": replay.place_rooms.get(robot, {}),
                    "rows": rows})
    return out


def _nice_steps() -> Iterator[float]:
    """10, 20, 50, 100, 200, 500, ... seconds."""
    scale = 1.0
    while True:
        yield from (10 * scale, 20 * scale, 50 * scale)
        scale *= 10


def timeline_ticks(end: float, most: int = MAX_TICKS) -> list[float]:
    """Labelled times of the timeline from 0 to ``end``: a round step (the shortest of 10, 20
    (over 60 s), 50 (over 200 s), 100, 200, 500, ... s) that gives at most ``most`` of them."""
    shortest = 50.0 if end > 200 else 20.0 if end > 60 else 10.0
    step = next(s for s in _nice_steps() if s >= shortest and end / s < most)
    return [i * step for i in range(int(end // step) + 1)]


def _bounds(replay: Replay) -> tuple[float, float, float, float]:
    """What the plan shows: the rooms, and the robots' map when there is one."""
    grid = replay.occupancy
    return replay.plan.bounds if grid is None else union(replay.plan.bounds, grid.bounds())


def page_data(replay: Replay) -> JsonObject:
    """Everything the page's script draws, as plain JSON values."""
    run, plan = replay.run, replay.plan
    return {
        "instruction": run.instruction, "scenario": run.scenario, "planner": run.planner,
        "knowledge_name": run.knowledge, "seed": run.seed, "success": run.success,
        "makespan": run.makespan, "clock": run.clock, "end": replay.end, "ticks": timeline_ticks(replay.end),
        "delivered": run.delivered, "undelivered": run.undelivered, "halted": run.halted, "notes": run.notes,
        "bounds": list(_bounds(replay)),
        "map": page_map(replay.occupancy) if replay.occupancy is not None else None,
        "rooms": [{"id": r.id, "outline": r.outline, "centre": r.centre, "gather": r.gather,
                   "zone": r.zones[0] if r.zones else ""} for r in plan.rooms.values()],
        "doors": [{"a": d.a, "b": d.b, "at": d.at} for d in plan.doors],
        "robots": _robots(replay), "allocation": _allocation(replay),
        "reallocations": [r.model_dump(mode="json", by_alias=True) for r in run.reallocations],
        "knowledge": _knowledge(replay), "object": replay.object, "colours": palette(),
    }


def render_page(replay: Replay) -> str:
    """The replay page as one HTML document (inline script and style, nothing fetched)."""
    folder = resources.files("onsite.viz") / "templates"
    env = jinja2.Environment(loader=jinja2.FunctionLoader(lambda n: (folder / n).read_text()),
                             autoescape=True, undefined=jinja2.StrictUndefined)
    return env.get_template(TEMPLATE).render(data=page_data(replay), title=replay.run.instruction)


def write_page(replay: Replay, path: Path) -> Path:
    """Write the replay page to ``path``."""
    return write_view(path, render_page(replay).encode("utf-8"), "page", "run.html", "html")
