"""The task queue in SQLite (the standard library's sqlite3, WAL): tasks, their plans, steps,
results and fates, in a versioned schema.

The schema's version is the database's ``user_version`` and its owner the ``application_id``;
a database that is not onsite's, is of a newer version or cannot be read is refused in one
line and left as it is (never overwritten).
"""

from __future__ import annotations

import json
import sqlite3
import time
from pathlib import Path

from onsite.errors import UsageError
from onsite.execution.trace import Step
from onsite.runs import RunResult
from onsite.service.tasks import Task, TaskPlan, TaskState, TaskStep

SCHEMA_VERSION = 1
APPLICATION_ID = 0x6F6E7374  # "onst"
_SCHEMA = """
CREATE TABLE tasks (
    id INTEGER PRIMARY KEY AUTOINCREMENT,
    instruction TEXT NOT NULL,
    planner TEXT NOT NULL,
    priority INTEGER NOT NULL DEFAULT 0,
    state TEXT NOT NULL,
    reason TEXT NOT NULL DEFAULT '',
    robots TEXT NOT NULL DEFAULT '[]',
    plan TEXT,
    result TEXT,
    journal TEXT NOT NULL DEFAULT '',
    submitted REAL NOT NULL,
    planned REAL,
    started REAL,
    finished REAL
);
CREATE INDEX tasks_state ON tasks (state);
CREATE TABLE steps (
    task INTEGER NOT NULL REFERENCES tasks (id),
    robot TEXT NOT NULL,
    n INTEGER NOT NULL,
    step TEXT NOT NULL,
    PRIMARY KEY (task, robot, n)
);
"""


class TaskStore:
    """The service's tasks in one SQLite file (used from the service's event loop only)."""

    def __init__(self, path: Path) -> None:
        self.path = path
        self.db = _open(path)

    def close(self) -> None:
        self.db.close()

    def add(self, instruction: str, planner: str, priority: int) -> Task:
        """A new queued task."""
        with self.db:
            cur = self.db.execute(
                "INSERT INTO tasks (instruction, planner, priority, state, submitted) "
                "VALUES (?, ?, ?, ?, ?)", (instruction, planner, priority, TaskState.QUEUED.value,
                                           round(time.time(), 3)))
        return self.get(int(cur.lastrowid or 0))

    def get(self, task_id: int) -> Task:
        """One task with its steps; KeyError when there is none."""
        row = self.db.execute("SELECT * FROM tasks WHERE id = ?", (task_id,)).fetchone()
        if row is None:
            raise KeyError(task_id)
        steps = self.db.execute("SELECT robot, step FROM steps WHERE task = ? ORDER BY robot, n",
                                (task_id,)).fetchall()
        return _task(row, [TaskStep(robot=r, step=Step.model_validate_json(s)) for r, s in steps])

    def tasks(self, states: list[TaskState] | None = None, limit: int = 1000) -> list[Task]:
        """Tasks (without steps), oldest first; only those in ``states`` when given."""
        if states:
            marks = ",".join("?" * len(states))
            rows = self.db.execute(f"SELECT * FROM tasks WHERE state IN ({marks}) ORDER BY id "
                                   "DESC LIMIT ?", [*(s.value for s in states), limit]).fetchall()
        else:
            rows = self.db.execute("SELECT * FROM tasks ORDER BY id DESC LIMIT ?", (limit,)).fetchall()
        return [_task(r, []) for r in reversed(rows)]

    def counts(self) -> dict[str, int]:
        """How many tasks are in each state."""
        rows = self.db.execute("SELECT state, count(*) FROM tasks GROUP BY state").fetchall()
        return {str(state): int(n) for state, n in rows}

    def update(self, task_id: int, **fields: object) -> None:
        """Set some of a task's columns (plan and result as their models, robots as a list)."""
        values = {k: _column(v) for k, v in fields.items()}
        sets = ", ".join(f"{k} = ?" for k in values)
        with self.db:
            self.db.execute(f"UPDATE tasks SET {sets} WHERE id = ?", [*values.values(), task_id])

    def add_step(self, task_id: int, robot: str, step: Step) -> None:
        with self.db:
            self.db.execute("INSERT OR REPLACE INTO steps (task, robot, n, step) VALUES (?, ?, ?, ?)",
                            (task_id, robot, step.step, step.model_dump_json()))

    def clear_steps(self, task_id: int) -> None:
        with self.db:
            self.db.execute("DELETE FROM steps WHERE task = ?", (task_id,))

    def journal(self, task_id: int) -> str:
        row = self.db.execute("SELECT journal FROM tasks WHERE id = ?", (task_id,)).fetchone()
        return str(row[0]) if row else ""


def _column(value: object) -> object:
    if isinstance(value, TaskPlan | RunResult):
        return value.model_dump_json()
    if isinstance(value, list):
        return json.dumps(value)
    if isinstance(value, TaskState):
        return value.value
    return value


def _task(row: sqlite3.Row, steps: list[TaskStep]) -> Task:
    result = RunResult.model_validate_json(row["result"]) if row["result"] else None
    return Task(id=row["id"], instruction=row["instruction"], planner=row["planner"],
                priority=row["priority"], state=TaskState(row["state"]), reason=row["reason"],
                robots=json.loads(row["robots"]),
                plan=TaskPlan.model_validate_json(row["plan"]) if row["plan"] else None,
                steps=steps, fates=result.fates if result else [], result=result,
                submitted=row["submitted"], planned=row["planned"], started=row["started"],
                finished=row["finished"])


def _open(path: Path) -> sqlite3.Connection:
    """The database at ``path``, made with the schema when new; refused in one line (and left as
    it is) when it is not onsite's, is newer than this onsite or cannot be read."""
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        db = sqlite3.connect(path, isolation_level="DEFERRED", check_same_thread=False)
    except (OSError, sqlite3.Error) as err:
        raise UsageError(f"{path}: cannot open the task database ({err})", param="data") from None
    db.row_factory = sqlite3.Row
    try:
        _check(db, path)
    except BaseException:
        db.close()
        raise
    return db


def _check(db: sqlite3.Connection, path: Path) -> None:
    fix = "move it aside (it is left as it is) or give another --data folder"
    try:
        app, version = (db.execute(f"PRAGMA {p}").fetchone()[0] for p in ("application_id", "user_version"))
        tables = db.execute("SELECT count(*) FROM sqlite_master").fetchone()[0]
    except sqlite3.DatabaseError as err:
        raise UsageError(f"{path}: not a readable task database ({err}): {fix}", param="data") from None
    if app == 0 and version == 0 and tables == 0:
        db.execute("PRAGMA journal_mode = WAL")
        with db:
            db.executescript(_SCHEMA)
            db.execute(f"PRAGMA application_id = {APPLICATION_ID}")
            db.execute(f"PRAGMA user_version = {SCHEMA_VERSION}")
        return
    if app != APPLICATION_ID:
        raise UsageError(f"{path}: not an onsite task database: {fix}", param="data")
    if version > SCHEMA_VERSION:
        raise UsageError(f"{path}: a task database of schema version {version}, newer than this "
                         f"onsite's ({SCHEMA_VERSION}): upgrade onsite, or {fix}", param="data")
    try:
        db.execute("PRAGMA journal_mode = WAL")
        db.execute("SELECT id FROM tasks LIMIT 1").fetchall()
    except sqlite3.DatabaseError as err:
        raise UsageError(f"{path}: not a readable task database ({err}): {fix}", param="data") from None
