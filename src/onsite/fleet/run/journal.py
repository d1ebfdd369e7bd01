"""The coordinator's journal of a fleet run (JSONL): the run, its plan, each call and outcome.

Written as the run goes, one line per record; a call is flushed before it is sent, so a run
that crashes leaves every call it sent. An outcome rides on the next flush (the robot's next
call, a plan, the end): lost in a crash, its call is sent again under its own id on resume and
answered from the robot's (or the world's) record, never run twice. ``onsite run --resume RUN``
reads it back: every plan as made, and per robot the calls in the order sent with their
outcomes (a call sent but unanswered has none). Records are typed (``JournalRecord``); a torn
last line (a crash mid-write) is reported and the rest read.
"""

from __future__ import annotations

import logging
import os
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Annotated, Literal, TextIO

from pydantic import BaseModel, Field, TypeAdapter, ValidationError

from onsite.core.skills import Outcome, SkillCall
from onsite.errors import UsageError, first_problem
from onsite.files import PUBLIC, create_once, open_append
from onsite.limits import Seed, Timestamp, one_line, read_text_file
from onsite.planning import Allocation, Assignment, Decomposition
from onsite.runs import GivenPlan, Plan

log = logging.getLogger(__name__)
JOURNAL_VERSION = 1
"""The journal's record format; a journal of another version is refused, naming both."""
MAX_JOURNAL_BYTES = 200_000_000
"""A journal read back holds at most this much (a run of about 500,000 calls)."""


def new_run_id() -> str:
    """A run id that sorts by start time: ``YYYYmmdd-HHMMSS-xxxx``."""
    import secrets

    return time.strftime("%Y%m%d-%H%M%S", time.gmtime()) + "-" + secrets.token_hex(2)


def runs_dir() -> Path:
    """Where run journals go by default (the cache's ``runs`` folder)."""
    from onsite.cache_dirs import cache_dir

    return cache_dir("runs")


def journal_path(run: str) -> Path:
    """The journal of ``run``: a path to a file, or a run id in the runs folder."""
    path = Path(run)
    if path.suffix == ".jsonl" or path.exists():
        return path
    return runs_dir() / f"{run}.jsonl"


MAX_JOURNAL_VERSION = 1_000
"""Versions a journal's run record may name (any but ``JOURNAL_VERSION`` is refused, naming both)."""


class _Record(BaseModel):
    time: Timestamp = Field(default_factory=lambda: round(time.time(), 3))


class RunStarted(_Record):
    """The run: what was asked, of which fleet, with which planner and seed."""

    kind: Literal["run"] = "run"
    version: int = Field(default=JOURNAL_VERSION, ge=1, le=MAX_JOURNAL_VERSION, strict=True)
    instruction: str
    planner: str
    fleet: str
    seed: Seed
    resumed: bool = False


class PlanMade(_Record):
    """A plan: the first, or a reallocated one (``halted`` names the robot that halted)."""

    kind: Literal["plan"] = "plan"
    instruction: str
    planner: str
    decomposition: Decomposition
    allocation: dict[str, Assignment]
    halted: str = ""


class CallSent(_Record):
    """A call as sent to a robot's incarnation, before it is sent."""

    kind: Literal["call"] = "call"
    robot: str
    id: str
    incarnation: str
    call: SkillCall


class CallAnswered(_Record):
    """A call's outcome."""

    kind: Literal["outcome"] = "outcome"
    robot: str
    id: str
    outcome: Outcome


class RunEnded(_Record):
    """The run ended (interrupted or not)."""

    kind: Literal["end"] = "end"
    success: bool


JournalRecord = Annotated[RunStarted | PlanMade | CallSent | CallAnswered | RunEnded,
                          Field(discriminator="kind")]
_RECORD: TypeAdapter[JournalRecord] = TypeAdapter(JournalRecord)


class JournalWriteError(UsageError):
    """The run's journal could not be written (a full disk, an I/O error, the file removed or
    replaced): the run stops, and what was written before stays readable."""


class Journal:
    """Appends a run's records to its JSONL file (calls, plans and the end flushed at once).

    A write that fails, or a journal found removed or replaced (checked before every record),
    raises ``JournalWriteError`` (one line: what happened, where the records are) at once and
    on every later write, after telling ``on_failure``; nothing more is written. A removed or
    replaced journal's records so far are written back (to its path, or beside what replaced it)."""

    def __init__(self, path: Path, on_failure: Callable[[JournalWriteError], None] | None = None) -> None:
        self.path = path
        self.on_failure = on_failure
        self.failure: JournalWriteError | None = None
        self._out: TextIO = open_append(path, "run journal", "journal")
        self._file = _identity(os.fstat(self._out.fileno()))

    def write(self, record: RunStarted | PlanMade | CallSent | CallAnswered | RunEnded,
              flush: bool = True) -> None:
        """One record; ``flush=False`` leaves it for the next flush (one system call fewer)."""
        if self.failure is not None:
            raise self.failure
        try:
            self._check_in_place()
            self._out.write(record.model_dump_json() + "\n")
            if flush:
                self._out.flush()
        except OSError as err:
            self._fail(f"run journal {self.path}: cannot write to it ({err.strerror or err}): the "
                       f"run was stopped; the records written before stay in {self.path}")

    def _check_in_place(self) -> None:
        """Fail when the journal's path no longer names the file being written."""
        try:
            here = _identity(os.stat(self.path))
        except FileNotFoundError:
            here = None
        if here == self._file:
            return
        what = "removed" if here is None else "replaced"
        saved = self._recover(self.path if here is None else _beside(self.path))
        self._fail(f"run journal {self.path} was {what} mid-run: the run was stopped; {saved}")

    def _recover(self, target: Path) -> str:
        """Write the records so far (read back through the open file, Linux's /proc) to
        ``target``; says where they are, or that they are gone."""
        try:
            self._out.flush()
            with open(f"/proc/self/fd/{self._out.fileno()}", "rb") as back:
                data = back.read(MAX_JOURNAL_BYTES + 1)
            made = create_once(target, data.decode("utf-8", errors="replace"), "run journal", PUBLIC)
        except (OSError, UsageError) as err:
            return one_line(f"its records so far could not be written back ({err})")
        if not made:
            return f"its records so far could not be written back: {target} exists"
        return f"its records so far are written back to {target}"

    def _fail(self, message: str) -> None:
        self.failure = JournalWriteError(one_line(message), param="journal")
        if self.on_failure is not None:
            self.on_failure(self.failure)
        raise self.failure

    def plan(self, made: Plan) -> None:
        """The run's plan hook: the plan and every reallocated plan."""
        self.write(PlanMade(instruction=made.instruction, planner=made.planner,
                            decomposition=made.decomposition, allocation=dict(made.allocation),
                            halted=made.halted))

    def call(self, robot: str, call_id: str, incarnation: str, call: SkillCall,
             outcome: Outcome | None) -> None:
        """The remote backends' call log: a call as sent, then its outcome."""
        if outcome is None:
            self.write(CallSent(robot=robot, id=call_id, incarnation=incarnation, call=call))
        else:
            self.write(CallAnswered(robot=robot, id=call_id, outcome=outcome), flush=False)

    def close(self) -> None:
        """Close the file; after a failure, what could not be written is dropped quietly."""
        try:
            self._out.close()
        except OSError as err:
            if self.failure is None:
                self.failure = JournalWriteError(one_line(
                    f"run journal {self.path}: cannot write its last records ({err.strerror or err}); "
                    f"the records written before stay in {self.path}"), param="journal")


def _identity(stat: os.stat_result) -> tuple[int, int]:
    return stat.st_dev, stat.st_ino


def _beside(path: Path) -> Path:
    """Where a replaced journal's records go: ``run.jsonl`` -> ``run.recovered.jsonl``."""
    return path.with_name(f"{path.stem}.recovered{path.suffix or '.jsonl'}")


@dataclass
class Recorded:
    """One call of a journaled run: its id, the call, and its outcome once answered."""

    id: str
    call: SkillCall
    outcome: Outcome | None = None


@dataclass
class RunRecord:
    """A journaled run read back: what was asked, every plan (the first is the one resumed),
    each robot's calls, and whether its last line was torn."""

    run: RunStarted
    plans: list[PlanMade]
    calls: dict[str, list[Recorded]] = field(default_factory=dict)
    ended: bool = False
    torn: bool = False

    @property
    def instruction(self) -> str:
        return self.run.instruction

    @property
    def decomposition(self) -> Decomposition:
        return self.plans[0].decomposition

    @property
    def allocation(self) -> Allocation:
        return dict(self.plans[0].allocation)

    def given(self) -> GivenPlan:
        """The plan a resumed run executes: the first, as made."""
        return GivenPlan(decomposition=self.decomposition, allocation=self.allocation)


def read_records(path: Path) -> tuple[list[JournalRecord], bool]:
    """The journal's records and whether its last line was torn (reported, left out); any other
    line that is not a record is a usage error naming it."""
    try:
        lines = read_text_file(path, "run journal", MAX_JOURNAL_BYTES).splitlines()
    except UsageError as err:  # missing, unreadable, over the limit, not UTF-8
        why = str(err).removeprefix(f"{path}: ")
        raise UsageError(f"{path}: cannot read it as a run journal ({why})", param="resume") from err
    records: list[JournalRecord] = []
    for n, line in enumerate(lines, 1):
        if not line.strip():
            continue
        try:
            records.append(_RECORD.validate_json(line))
        except ValidationError as err:
            if n == len(lines) and records:
                log.warning("%s: its last line is torn (a crash mid-write): left out", path)
                return records, True
            place, msg = first_problem(err)
            raise UsageError(one_line(f"{path}: line {n} is not a run journal record ({place}: "
                                      f"{msg[:200]}); give a journal onsite wrote"),
                             param="resume") from err
    return records, False


def read_journal(path: Path) -> RunRecord:
    """The run a journal holds; a missing, foreign, other-version or planless one is refused."""
    if not path.is_file():
        raise UsageError(f"no run journal {path}: give a run id or a journal file", param="resume")
    records, torn = read_records(path)
    run = next((r for r in records if isinstance(r, RunStarted)), None)
    if run is None:
        raise UsageError(f"{path} is not a run journal (no run record); give a journal onsite "
                         "wrote", param="resume")
    if run.version != JOURNAL_VERSION:
        raise UsageError(f"run journal {path} is of version {run.version}; this onsite reads "
                         f"version {JOURNAL_VERSION}", param="resume")
    plans = [r for r in records if isinstance(r, PlanMade)]
    if not plans:
        raise UsageError(f"run journal {path} holds no plan: the run stopped before planning; "
                         "start it again", param="resume")
    record = RunRecord(run=run, plans=plans, torn=torn)
    by_id: dict[str, Recorded] = {}
    for r in records:
        if isinstance(r, CallSent) and r.id not in by_id:
            by_id[r.id] = Recorded(id=r.id, call=r.call)
            record.calls.setdefault(r.robot, []).append(by_id[r.id])
        elif isinstance(r, CallAnswered) and r.id in by_id:
            by_id[r.id].outcome = r.outcome
        elif isinstance(r, RunEnded):
            record.ended = True
    return record
