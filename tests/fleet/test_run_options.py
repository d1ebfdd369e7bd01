"""Every run option on the fleet path is honoured or refused, never dropped: adapt reaches the
plans, observations are recorded, a journal is written and read back typed."""

from __future__ import annotations

import asyncio
import json
from pathlib import Path

import pytest
from fleetcheck import DEMO
from fleetproc import LocalFleet

from onsite.errors import UsageError
from onsite.fleet.run.coordinator import Fleet
from onsite.fleet.run.journal import read_journal
from onsite.fleet.wire.session import Endpoints
from onsite.runs import RunStatus, run, run_spec
from test_run_spec import Recording


def fleet_of(world: LocalFleet) -> Fleet:
    return Fleet(endpoints=Endpoints(connect=(world.endpoint,)), name=world.name, wait=2)


def test_adapt_observations_and_journal_are_honoured_on_a_fleet(fresh_world: LocalFleet,
                                                                tmp_path: Path) -> None:
    planner = Recording()
    spec = run_spec(instruction=DEMO, planner=planner, adapt=True,
                    record_observations=tmp_path / "obs.jsonl", journal=tmp_path / "run.jsonl")
    result = asyncio.run(run(spec, fleet_of(fresh_world)))
    assert planner.adapted == [True]
    assert result.run_status is RunStatus.SUCCEEDED and sorted(result.delivered) == ["apple", "banana"]
    for robot in ("robot1", "robot2"):
        sessions = [json.loads(line) for line in
                    (tmp_path / f"obs.{robot}.jsonl").read_text().splitlines() if line.strip()]
        assert sessions and all(s["words"] for s in sessions)
    record = read_journal(tmp_path / "run.jsonl")
    assert record.ended and record.instruction == DEMO and len(record.plans) == 1
    assert sorted(record.calls) == ["robot1", "robot2"]
    assert all(c.outcome is not None for calls in record.calls.values() for c in calls)


def test_a_journals_torn_last_line_is_reported_and_the_rest_read(fresh_world: LocalFleet,
                                                                 tmp_path: Path,
                                                                 caplog: pytest.LogCaptureFixture
                                                                 ) -> None:
    path = tmp_path / "run.jsonl"
    asyncio.run(run(run_spec(instruction=DEMO, planner=Recording(), journal=path),
                    fleet_of(fresh_world)))
    whole = read_journal(path)
    path.write_text(path.read_text() + '{"kind": "call", "robot": "rob')
    torn = read_journal(path)
    assert torn.torn and not whole.torn and torn.calls.keys() == whole.calls.keys()
    assert "torn" in caplog.text
    lines = path.read_text().splitlines()
    path.write_text("\n".join([lines[0], "not json", *lines[1:]]) + "\n")
    with pytest.raises(UsageError, match="line 2 is not a run journal record"):
        read_journal(path)


def test_a_file_that_is_not_a_journal_is_refused_in_one_line(tmp_path: Path) -> None:
    path = tmp_path / "notes.jsonl"
    path.write_text('{"hello": "world"}\n')
    with pytest.raises(UsageError, match="not a run journal") as err:
        read_journal(path)
    assert len(str(err.value).splitlines()) == 1
    path.write_bytes(b"\xff\xfe\x00garbage")
    with pytest.raises(UsageError, match="cannot read it as a run journal"):
        read_journal(path)
    path.write_text('{"kind": "run", "version": 99, "instruction": "x", "planner": "p", '
                    '"fleet": "f", "seed": 0}\n')
    with pytest.raises(UsageError, match="version 99; this onsite reads version 1"):
        read_journal(path)
