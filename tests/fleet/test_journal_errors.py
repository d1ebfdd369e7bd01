"""A run journal that cannot be written mid-run (a full disk, a file size limit, the file removed
or replaced) stops the run with one line saying what happened and where the records are; what
was written before stays readable."""

from __future__ import annotations

import os
import select
import subprocess
import sys
import time
from pathlib import Path

import pytest
from fleetproc import LocalFleet

from onsite.core.skills import Skill, SkillCall
from onsite.errors import UsageError
from onsite.fleet.run.journal import (
    CallSent,
    Journal,
    JournalWriteError,
    PlanMade,
    RunStarted,
    read_journal,
    read_records,
)
from onsite.planning import Decomposition
from onsite.planning.types import Assignment, make_subtasks

DEMO = "Could you please find an apple and a banana?"


def _started(path: Path) -> tuple[Journal, list[JournalWriteError]]:
    """A journal with a run and its plan written, and the failures it reported."""
    failures: list[JournalWriteError] = []
    journal = Journal(path, on_failure=failures.append)
    journal.write(RunStarted(instruction="find the apple", planner="grounded", fleet="f", seed=0))
    journal.write(PlanMade(instruction="find the apple", planner="grounded",
                           decomposition=Decomposition(subtasks=make_subtasks(["apple"]), status="ok"),
                           allocation={"s1": Assignment(robot="robot1", reason="knows it")}))
    return journal, failures


def _call(n: int) -> CallSent:
    return CallSent(robot="robot1", id=f"c{n}", incarnation="i1",
                    call=SkillCall(skill=Skill.NAVIGATION, argument="kitchen"))


def _fails(journal: Journal, record: CallSent) -> str:
    with pytest.raises(JournalWriteError) as caught:
        journal.write(record)
    message = str(caught.value)
    assert len(message.splitlines()) == 1 and str(journal.path) in message
    return message


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full (a disk that is full)")
def test_a_full_disk_mid_run_is_one_line_and_what_was_written_stays(tmp_path: Path) -> None:
    path = tmp_path / "run.jsonl"
    journal, failures = _started(path)
    journal.write(_call(1))
    full = os.open("/dev/full", os.O_WRONLY)
    os.dup2(full, journal._out.fileno())  # the same descriptor now writes to a full disk
    os.close(full)
    message = _fails(journal, _call(2))
    assert "No space left on device" in message and "the run was stopped" in message
    assert failures == [journal.failure]
    assert _fails(journal, _call(3)) == message  # nothing more is tried
    journal.close()  # what could not be written is dropped quietly
    record = read_journal(path)
    assert [c.id for c in record.calls["robot1"]] == ["c1"] and not record.torn


def test_a_removed_journal_is_written_back_and_the_run_stopped(tmp_path: Path) -> None:
    path = tmp_path / "run.jsonl"
    journal, failures = _started(path)
    journal.write(_call(1), flush=False)  # still in the buffer when the file goes
    path.unlink()
    message = _fails(journal, _call(2))
    assert "was removed mid-run" in message and f"written back to {path}" in message
    journal.close()
    assert len(failures) == 1 and [c.id for c in read_journal(path).calls["robot1"]] == ["c1"]


def test_a_journal_replaced_by_a_folder_is_written_beside_it(tmp_path: Path) -> None:
    path = tmp_path / "run.jsonl"
    journal, _ = _started(path)
    path.rename(tmp_path / "moved.jsonl")
    path.mkdir()
    message = _fails(journal, _call(1))
    beside = tmp_path / "run.recovered.jsonl"
    assert "was replaced mid-run" in message and str(beside) in message
    assert len(read_journal(beside).plans) == 1 and len(read_records(beside)[0]) == 2
    beside.write_text("")  # a second failure would not overwrite what is there
    other, _ = _started(tmp_path / "b.jsonl")
    (tmp_path / "b.jsonl").unlink()
    (tmp_path / "b.jsonl").mkdir()
    (tmp_path / "b.recovered.jsonl").write_text("kept\n")
    assert "exists" in _fails(other, _call(1))
    assert (tmp_path / "b.recovered.jsonl").read_text() == "kept\n"


@pytest.mark.skipif(not Path("/dev/full").exists(), reason="needs /dev/full (a disk that is full)")
def test_records_that_cannot_be_written_at_the_end_are_said_not_raised(tmp_path: Path) -> None:
    journal, failures = _started(tmp_path / "run.jsonl")
    journal.write(_call(1), flush=False)  # still in the buffer
    full = os.open("/dev/full", os.O_WRONLY)
    os.dup2(full, journal._out.fileno())
    os.close(full)
    journal.close()
    assert journal.failure is not None and "cannot write its last records" in str(journal.failure)
    assert failures == [] and len(read_records(tmp_path / "run.jsonl")[0]) == 2


def test_a_journal_error_is_a_usage_error_naming_the_option(tmp_path: Path) -> None:
    journal, _ = _started(tmp_path / "run.jsonl")
    (tmp_path / "run.jsonl").unlink()
    with pytest.raises(UsageError) as caught:
        journal.write(_call(1))
    assert caught.value.param == "journal"


def _read_until_a_call(fifo: int, proc: subprocess.Popen[str], deadline: float) -> bytes:
    """What the run writes to its journal until its first call record (or it ends)."""
    seen = b""
    while b'"kind":"call"' not in seen and proc.poll() is None and time.monotonic() < deadline:
        if select.select([fifo], [], [], 0.1)[0]:
            seen += os.read(fifo, 65536)
    return seen


def test_the_cli_run_whose_journal_breaks_mid_run_ends_with_one_line(fresh_world: LocalFleet,
                                                                     tmp_path: Path) -> None:
    journal = tmp_path / "run.jsonl"
    os.mkfifo(journal)  # a journal piped to a reader that goes away mid-run
    fifo = os.open(journal, os.O_RDWR | os.O_NONBLOCK)  # a reader that sees no end of file
    proc = subprocess.Popen([sys.executable, "-m", "onsite", "run", DEMO, "--planner", "grounded",
                             "--fleet", "--connect", fresh_world.endpoint, "--fleet-name",
                             fresh_world.name, "--wait-robots", "robot1,robot2", "--journal",
                             str(journal), "--json"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=fresh_world.env)
    try:
        written = _read_until_a_call(fifo, proc, time.monotonic() + 60)
    finally:
        os.close(fifo)  # every later write fails: a broken pipe
    out, err = proc.communicate(timeout=120)
    assert b'"kind":"plan"' in written and b'"kind":"call"' in written, (written, err)
    assert proc.returncode == 2 and "Traceback" not in err and out == "", err
    lines = err.strip().splitlines()
    assert len(lines) == 1, err  # the error alone: no warning of a backend fault before it
    last = lines[0]
    assert last.startswith(f"error: --journal: run journal {journal}: cannot write to it (Broken "
                           "pipe): the run was stopped"), last
