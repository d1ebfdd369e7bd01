"""Every view input bounded: `onsite view`'s run file, and recordings and pages of any run."""

from __future__ import annotations

import json
import os
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from helpers import cli_one_line_error, loads_or_one_line, tiny_knowledge, tiny_scenario
from onsite.errors import UsageError
from onsite.pipeline import RunResult, run_simulated
from onsite.planning.planners.registry import make_planner
from onsite.viz import build_replay
from onsite.viz.channels import MAX_RUN_SAMPLES, MAX_STEP_SAMPLES, run_messages
from onsite.viz.page import MAX_TICKS, page_data, timeline_ticks
from onsite.viz.runfile import MAX_VIEW_SECONDS, read_run

Edit = Callable[[dict[str, Any]], None]


def _first_step(run: dict[str, Any]) -> dict[str, Any]:
    step: dict[str, Any] = run["robots"]["robot1"]["steps"][0]
    return step


def _set_makespan(value: float) -> Edit:
    return lambda run: run.__setitem__("makespan", value)


def _step_ends_before_it_starts(run: dict[str, Any]) -> None:
    step = _first_step(run)
    step["start"], step["end"] = 10.0, 5.0


def _step_ends_at_nan(run: dict[str, Any]) -> None:
    _first_step(run)["end"] = float("nan")


@pytest.fixture
def saved(run: RunResult, tmp_path: Path) -> Callable[[Edit | None], Path]:
    """The run saved as ``onsite run --json`` prints it, after an edit."""
    def save(edit: Edit | None = None) -> Path:
        data = run.model_dump(mode="json")
        if edit is not None:
            edit(data)
        path = tmp_path / "run.json"
        path.write_text(json.dumps(data))  # json writes NaN and Infinity as Python reads them
        return path
    return save


@pytest.mark.parametrize(("edit", "said"), [
    (_set_makespan(float("nan")), "NaN: only finite numbers are allowed"),
    (_set_makespan(float("inf")), "Infinity: only finite numbers are allowed"),
    (_set_makespan(1e308), "makespan: Input should be less than or equal to 1000000000"),
    (_set_makespan(1e12), "makespan: Input should be less than or equal to 1000000000"),
    (_set_makespan(-1.0), "makespan: Input should be greater than or equal to 0"),
    (_step_ends_at_nan, "NaN: only finite numbers are allowed"),
    (_step_ends_before_it_starts, "robot 'robot1' step 1 ends (5 s) before it starts (10 s)"),
])
def test_view_refuses_a_run_no_view_can_draw_with_one_line(
        saved: Callable[[Edit | None], Path], capsys: pytest.CaptureFixture[str], edit: Edit,
        said: str, tmp_path: Path) -> None:
    page = tmp_path / "run.html"
    line = cli_one_line_error(capsys, "view", str(saved(edit)), "--html", str(page))
    assert said in line
    assert not page.exists()  # no blank page


@pytest.mark.parametrize(("content", "said"), [
    (b"[" * 100_000 + b"]" * 100_000, "nested too deeply"),
    (b"[" * 40 + b"]" * 40, "nested deeper than"),
    (b'{"instruction": "\xff"}', "not UTF-8 text (invalid byte at offset 17)"),
    (b'{"makespan": 1e400}', "the number 1e400 is too large"),
    (b"", "not valid JSON"),
])
def test_view_refuses_a_malformed_file_with_one_line(
        tmp_path: Path, capsys: pytest.CaptureFixture[str], content: bytes, said: str) -> None:
    path = tmp_path / "run.json"
    path.write_bytes(content)
    assert said in cli_one_line_error(capsys, "view", str(path), "--html", str(tmp_path / "p.html"))


def test_a_saved_run_reads_back_unchanged(saved: Callable[[Edit | None], Path], run: RunResult) -> None:
    assert read_run(saved(None)) == run


JSON_VALUES = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats() | st.text(max_size=8),
    lambda inner: st.lists(inner, max_size=4) | st.dictionaries(st.text(max_size=8), inner, max_size=4),
    max_leaves=30,
)


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(edit_at=st.sampled_from(["makespan", "seed", "robots", "subtasks", "allocation", "success"]),
       value=JSON_VALUES)
@example(edit_at="robots", value={"\x1e": None})  # a control character in a key: still one line
def test_any_value_in_a_run_file_loads_or_is_one_line(
        saved: Callable[[Edit | None], Path], edit_at: str, value: Any) -> None:
    path = saved(lambda run: run.__setitem__(edit_at, value))
    loaded = loads_or_one_line(read_run, path)
    if isinstance(loaded, RunResult):  # whatever loads is drawable: finite, in range
        assert 0.0 <= loaded.makespan <= MAX_VIEW_SECONDS


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(start=st.floats(allow_nan=True, allow_infinity=True),
       end=st.floats(allow_nan=True, allow_infinity=True))
def test_any_step_times_load_only_when_drawable(
        saved: Callable[[Edit | None], Path], start: float, end: float) -> None:
    def edit(run: dict[str, Any]) -> None:
        step = _first_step(run)
        step["start"], step["end"] = start, end

    loaded = loads_or_one_line(read_run, saved(edit))
    assert (loaded is not None) == (0.0 <= start <= end <= MAX_VIEW_SECONDS)


@settings(max_examples=200, deadline=None)
@given(end=st.floats(min_value=0.0, max_value=1e308))
def test_the_timeline_has_a_few_round_ticks_however_long_the_run(end: float) -> None:
    ticks = timeline_ticks(end)
    assert 1 <= len(ticks) <= MAX_TICKS and ticks[0] == 0.0 and ticks[-1] <= end


def _long_run(tmp_path: Path, **simulator: Any) -> tuple[RunResult, Any]:
    sc = tiny_scenario(tmp_path, **simulator)
    run = run_simulated("bring the apple and the cup", sc, tiny_knowledge(), make_planner("grounded"))
    return run, sc


def test_skills_at_the_longest_duration_record_a_bounded_number_of_messages(tmp_path: Path) -> None:
    longest = {"navigation": 86_400, "object_detection": 86_400, "pick": 86_400, "place": 86_400}
    run, sc = _long_run(tmp_path, durations=longest)
    steps = sum(len(t.steps) for t in run.robots.values())
    assert run.makespan > 5 * 86_400  # at the old 0.5 s grid: over 2 million poses
    replay = build_replay(run, sc.site, tiny_knowledge())
    poses = [m for m in run_messages(replay) if m.topic == "/tf"]
    keyframes = sum(len(k) for k in replay.tracks.values())
    most = len(run.robots) * (MAX_RUN_SAMPLES + 1) + steps * (MAX_STEP_SAMPLES + 3) + keyframes
    assert len(poses) <= most
    assert len(page_data(replay)["ticks"]) <= MAX_TICKS


def test_a_speed_whose_trips_would_outlast_any_run_is_refused_before_it(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from helpers import tiny_scenario_dict, write_scenario

    data = tiny_scenario_dict()
    data["simulator"]["speed"] = 1e-300  # travel would take 1e300 s: past any run's clock
    scenario = write_scenario(tmp_path, data)
    page, recording = tmp_path / "run.html", tmp_path / "run.mcap"
    line = cli_one_line_error(capsys, "run", "bring the apple", "--scenario", str(scenario),
                              "--knowledge", "learned:5", "--planner", "grounded", "--json",
                              "--html", str(page), "--record", str(recording))
    assert "simulator.speed: Input should be greater than or equal to 0.01" in line
    assert not page.exists() and not recording.exists()


def test_a_full_device_is_one_line_and_the_result_is_still_printed(
        capsys: pytest.CaptureFixture[str], tmp_path: Path) -> None:
    if not Path("/dev/full").exists():
        pytest.skip("no /dev/full here")
    from onsite.cli import run_cli

    code = run_cli(["run", "find the banana", "--knowledge", "paper_tables", "--planner",
                    "grounded", "--json", "--record", "/dev/full"])
    out, err = capsys.readouterr()
    lines = [ln for ln in err.splitlines() if ln.strip() and not ln.startswith("wrote")]
    assert code == 2 and lines == ["error: --record: cannot write the recording to /dev/full "
                                   "(No space left on device)"], err
    assert json.loads(out)["success"] is True


def test_a_failed_page_write_leaves_the_old_page(tmp_path: Path, replay: Any,
                                                 monkeypatch: pytest.MonkeyPatch) -> None:
    from onsite.viz import write_page

    def full(fd: int) -> None:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "fsync", full)  # the disk fills as the page is written
    page = tmp_path / "run.html"
    page.write_text("the old page")
    with pytest.raises(UsageError, match=r"cannot write the page to .* \(No space left on device\)"):
        write_page(replay, page)
    assert page.read_text() == "the old page" and os.listdir(tmp_path) == ["run.html"]
