"""Task sets as JSONL: one ``{"id", "type", "instruction", "objects"}`` object a line."""

from __future__ import annotations

import json
from pathlib import Path

from pydantic import ValidationError

from onsite import files
from onsite.bench.tasks import Task
from onsite.errors import UsageError, first_problem
from onsite.limits import MAX_TASKS, MAX_TASKS_BYTES, check_shape, one_line, read_text_file
from onsite.scenario import Scenario


def tasks_text(tasks: list[Task]) -> str:
    """``tasks`` as JSONL text, one JSON object a line."""
    return "".join(t.model_dump_json() + "\n" for t in tasks)


def write_tasks(tasks: list[Task], path: Path) -> None:
    """Write ``tasks`` to ``path`` atomically, one JSON object a line (a symbolic link is
    refused)."""
    files.write_atomic(path, tasks_text(tasks), "task file", "out")


def read_tasks(path: Path, scenario: Scenario | None = None) -> list[Task]:
    """Read a JSONL task set; a bad line is a usage error naming ``file:line``.

    With ``scenario``, every object must be one of its labels.
    """
    lines = read_text_file(path, "task file", MAX_TASKS_BYTES).split("\n")
    tasks: list[Task] = []
    seen: set[str] = set()
    for n, line in enumerate(lines, start=1):
        if not line.strip():
            continue
        if len(tasks) == MAX_TASKS:
            raise UsageError(f"{path}:{n}: more than {MAX_TASKS:,} tasks, the limit; split the file")
        task = _parse_line(line, f"{path}:{n}")
        if task.id in seen:
            raise UsageError(one_line(f"{path}:{n}: duplicate task id {task.id!r}; give every task "
                                      "its own id"))
        if scenario is not None:
            _check_objects(task, scenario, f"{path}:{n}")
        seen.add(task.id)
        tasks.append(task)
    if not tasks:
        raise UsageError(f"{path}: no tasks; write one JSON object a line "
                         '({"id", "type", "instruction", "objects"})')
    return tasks


def _parse_line(line: str, where: str) -> Task:
    try:
        data = json.loads(line)
    except json.JSONDecodeError as err:
        raise UsageError(f"{where}: not valid JSON ({err.msg})") from err
    except (ValueError, RecursionError) as err:  # a 5000-digit number, nesting past the stack
        raise UsageError(f"{where}: not valid JSON (a value is too long or nested too deeply)") from err
    if not isinstance(data, dict):
        raise UsageError(f"{where}: expected an object with id, type, instruction, objects")
    check_shape(data, where)
    try:
        return Task.model_validate(data)
    except ValidationError as err:
        field, msg = first_problem(err, "line")
        raise UsageError(one_line(f"{where}: {field}: {msg}")) from err


def _check_objects(task: Task, scenario: Scenario, where: str) -> None:
    unknown = [o for o in task.objects if o not in scenario.objects]
    if unknown:
        raise UsageError(one_line(f"{where}: unknown object(s) {', '.join(unknown)} for scenario "
                                  f"{scenario.name}; use object ids of the scenario file"))
