"""The coordinator's journal of a fleet run (JSONL): the run, its plan, each call and outcome.

Written as the run goes, one line per record; a call is flushed before it is sent, so a run
that crashes leaves every call it sent. An outcome rides on the next flush (the robot's next
call, a plan, the end): lost in a crash, its call is sent again under its own id on resume and
answered from the robot's (or the world's) record, never run twice. ``onsite run --resume RUN``
reads it back: the plan as made, and per robot the calls in the order sent with their outcomes
(a call sent but unanswered has none).
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, TextIO

from onsite.core.skills import Outcome, SkillCall
from onsite.errors import UsageError
from onsite.pipeline import Plan
from onsite.planning import Allocation, Assignment, Decomposition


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


class Journal:
    """Appends a run's records to its JSONL file (calls, plans and the end flushed at once)."""

    def __init__(self, path: Path) -> None:
        self.path = path
        path.parent.mkdir(parents=True, exist_ok=True)
        self._out: TextIO = path.open("a", encoding="utf-8")

    def write(self, kind: str, flush: bool = True, **data: Any) -> None:
        """One record; ``flush=False`` leaves it for the next flush (one system call fewer)."""
        self._out.write(json.dumps({"kind": kind, "time": round(time.time(), 3), **data}) + "\n")
        if flush:
            self._out.flush()

    def plan(self, made: Plan) -> None:
        """The pipeline's ``on_plan``: the plan and every reallocated plan."""
        self.write("plan", instruction=made.instruction, planner=made.planner,
                   decomposition=made.decomposition.model_dump(mode="json"),
                   allocation={k: a.model_dump(mode="json") for k, a in made.allocation.items()},
                   halted=made.halted)

    def call(self, robot: str, call_id: str, incarnation: str, call: SkillCall,
             outcome: Outcome | None) -> None:
        """The remote backends' call log: a call as sent, then its outcome."""
        if outcome is None:
            self.write("call", robot=robot, id=call_id, incarnation=incarnation,
                       call=call.model_dump(mode="json"))
        else:
            self.write("outcome", flush=False, robot=robot, id=call_id,
                       outcome=outcome.model_dump(mode="json"))

    def close(self) -> None:
        self._out.close()


@dataclass
class Recorded:
    """One call of a journaled run: its id, the call, and its outcome once answered."""

    id: str
    call: SkillCall
    outcome: Outcome | None = None


@dataclass
class RunRecord:
    """A journaled run read back: what was asked, the first plan, and each robot's calls."""

    instruction: str
    planner: str
    fleet: str
    seed: int
    decomposition: Decomposition
    allocation: Allocation
    calls: dict[str, list[Recorded]] = field(default_factory=dict)
    ended: bool = False


def read_journal(path: Path) -> RunRecord:
    """The run a journal holds; a missing or planless journal is a usage error."""
    if not path.is_file():
        raise UsageError(f"no run journal {path}: give a run id or a journal file", param="resume")
    lines = [json.loads(line) for line in path.read_text(encoding="utf-8").splitlines() if line.strip()]
    run = next((r for r in lines if r["kind"] == "run"), None)
    plan = next((r for r in lines if r["kind"] == "plan"), None)
    if run is None or plan is None:
        raise UsageError(f"run journal {path} holds no plan: the run stopped before planning; "
                         "start it again", param="resume")
    record = RunRecord(
        instruction=run["instruction"], planner=run["planner"], fleet=run["fleet"], seed=run["seed"],
        decomposition=Decomposition.model_validate(plan["decomposition"]),
        allocation={k: Assignment.model_validate(a) for k, a in plan["allocation"].items()})
    by_id: dict[str, Recorded] = {}
    for r in lines:
        if r["kind"] == "call" and r["id"] not in by_id:
            by_id[r["id"]] = Recorded(id=r["id"], call=SkillCall.model_validate(r["call"]))
            record.calls.setdefault(r["robot"], []).append(by_id[r["id"]])
        elif r["kind"] == "outcome" and r["id"] in by_id:
            by_id[r["id"]].outcome = Outcome.model_validate(r["outcome"])
        elif r["kind"] == "end":
            record.ended = True
    return record
