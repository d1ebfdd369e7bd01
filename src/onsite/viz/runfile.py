"""A saved run (``onsite run --json``) read for the viewers, with the checks every input has.

The file is bounded in bytes and nesting, its numbers are finite, and its times are checked to
make sense and to fit a view: a recording's timestamps and a page's timeline hold at most
``MAX_VIEW_SECONDS`` of run time, and no step ends before it starts.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from pydantic import ValidationError

from onsite.errors import UsageError, first_problem
from onsite.limits import (
    MAX_ROBOTS,
    MAX_RUN_SECONDS,
    check_seed,
    check_shape,
    one_line,
    parse_json,
    read_text_file,
)
from onsite.pipeline import RunResult

MAX_RUN_BYTES = 20_000_000
MAX_STEPS = 20_000
MAX_RUN_VALUES = 400_000
"""The values (keys counted) a saved run may hold: about 16 a step, for ``MAX_STEPS`` steps."""
"""Skill calls of all robots in one viewed run."""
MAX_VIEW_SECONDS = MAX_RUN_SECONDS
"""Run seconds a view holds (1e9, about 31 years: a run's own limit): every time fits a
recording's timestamps."""


def read_run(path: Path) -> RunResult:
    """A run from ``onsite run --json`` output (or the ``result`` of ``bench exp2 --json``)."""
    where = str(path)
    if not path.exists():
        raise UsageError(f"{path}: no such file; give a run saved as JSON (what onsite run prints "
                         "with its JSON option)")
    data: Any = parse_json(read_text_file(path, "run file", MAX_RUN_BYTES), where, finite=True)
    check_shape(data, where, max_nodes=MAX_RUN_VALUES)
    if isinstance(data, dict) and isinstance(data.get("result"), dict):
        data = data["result"]
    if isinstance(data, dict) and "seed" in data:
        check_seed(data["seed"], where)  # before validation, which would take "3" or true
    try:
        run = RunResult.model_validate(data)
    except ValidationError as err:
        place, msg = first_problem(err)
        raise UsageError(one_line(f"{path}: not a run ({place}: {msg}); save one as JSON with "
                                  "onsite run")) from err
    check_viewable(run, where)
    return run


def _seconds(value: float, what: str, source: str) -> None:
    """``value`` is a time a view can show: finite, not negative, within the view's span."""
    if not 0.0 <= value <= MAX_VIEW_SECONDS:  # NaN fails this too
        raise UsageError(f"{source}: {what} is {value:g} s; a recording or page shows times from 0 "
                         f"to {MAX_VIEW_SECONDS:g} s (check the scenario's speeds and durations)")


def check_viewable(run: RunResult, source: str = "the run") -> None:
    """Refuse a run no view can draw in bounded time: too many robots or steps, a time that is
    not finite or out of the view's span, a step that ends before it starts."""
    if len(run.robots) > MAX_ROBOTS:
        raise UsageError(f"{source}: {len(run.robots):,} robots; a view shows at most {MAX_ROBOTS}")
    steps = sum(len(t.steps) for t in run.robots.values())
    if steps > MAX_STEPS:
        raise UsageError(f"{source}: {steps:,} steps; a view shows at most {MAX_STEPS:,}")
    _seconds(run.makespan, "the makespan", source)
    for robot, trace in run.robots.items():
        for s in trace.steps:
            what = f"robot {robot!r} step {s.step}"
            _seconds(s.start, f"the start of {what}", source)
            _seconds(s.end, f"the end of {what}", source)
            if s.end < s.start:
                raise UsageError(f"{source}: {what} ends ({s.end:g} s) before it starts "
                                 f"({s.start:g} s)")
    for r in run.reallocations:
        _seconds(r.time, f"the reallocation of {r.subtask!r}", source)
