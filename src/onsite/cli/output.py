"""What the report commands print and write: tables, JSON files, notes, progress with an ETA.

Tables go to stdout; notes, "wrote FILE" lines and progress to stderr, so ``--json`` output
stays clean. rich is imported on first use, not with the command line.
"""

from __future__ import annotations

import functools
import json
import math
import sys
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Any

import typer

from onsite import files
from onsite.core.documents import JsonObject
from onsite.limits import one_line

if TYPE_CHECKING:
    from rich.console import Console
    from rich.table import Table

    from onsite.bench.tables import Rows

Progress = Callable[[int, int], None]


@functools.cache
def out_console() -> Console:
    """The console on stdout (120 columns wide when stdout is not a terminal)."""
    from rich.console import Console

    return Console(width=None if sys.stdout.isatty() else 120)


@functools.cache
def err_console() -> Console:
    """The console on stderr."""
    from rich.console import Console

    return Console(stderr=True)


def shown(value: object) -> str:
    """``value`` as text a terminal shows as it is: control characters and escape sequences
    escaped (``\\x1b``), rich markup taken literally; the one escaping of every name, id,
    instruction and reason that reaches a terminal."""
    from rich.markup import escape

    return escape(one_line(str(value)))


def note(text: str) -> None:
    """One line on stderr (rich markup allowed)."""
    err_console().print(text)


def wrote(path: Path | str) -> None:
    """Say on stderr that ``path`` was written."""
    note(f"wrote {shown(path)}")


def table(rows: Rows, title: str) -> Table:
    """A rich table of plain rows, the first column left-aligned and the others right."""
    from rich.table import Table

    headers, body = rows
    out = Table(title=title, title_justify="left")
    for i, h in enumerate(headers):
        out.add_column(h, justify="left" if i == 0 else "right", no_wrap=i == 0)
    for r in body:
        out.add_row(*(shown(c) for c in r))
    return out


@contextmanager
def progress(what: str) -> Iterator[Progress]:
    """A transient bar with the time left on stderr (on a terminal); yields ``progress(done, total)``."""
    from rich.progress import (
        BarColumn,
        MofNCompleteColumn,
        TextColumn,
        TimeElapsedColumn,
        TimeRemainingColumn,
    )
    from rich.progress import Progress as Bar

    err = err_console()
    columns = (TextColumn(what), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
               TextColumn("left"), TimeRemainingColumn())
    with Bar(*columns, console=err, transient=True, disable=not err.is_terminal) as bar:
        task = bar.add_task(what, total=None)
        yield lambda done, total: bar.update(task, completed=done, total=total)


def report(data: JsonObject, *, out: Path | None, as_json: bool, heading: str,
           tables: list[tuple[Rows, str]]) -> None:
    """A command's result: the heading and tables on stdout (JSON instead with ``--json``), and
    the JSON written to ``out``."""
    if not as_json:
        console = out_console()
        console.print(heading)
        for rows, title in tables:
            console.print(table(rows, title))
    write_json(out, data, stdout=as_json)


def cache_note(summary: dict[str, JsonObject]) -> None:
    """Say when cached answers make the cost figures differ from a fresh run's."""
    calls = sum(s.get("llm_calls_per_task", 0.0) for s in summary.values())
    cached = sum(s.get("cached_calls_per_task", 0.0) for s in summary.values())
    if cached > 0:
        note(f"[yellow]note:[/] {cached / calls:.0%} of the model calls were answered from the "
             "response cache; token counts are of uncached calls only (--no-cache asks the model "
             "again)")


def finite(data: Any) -> Any:
    """``data`` with NaN and infinities as null, so the output is strict JSON."""
    if isinstance(data, float) and not math.isfinite(data):
        return None
    if isinstance(data, dict):
        return {k: finite(v) for k, v in data.items()}
    if isinstance(data, list | tuple):
        return [finite(v) for v in data]
    return data


def write_json(path: Path | None, data: JsonObject, stdout: bool = False) -> None:
    """Write ``data`` to ``path`` (when given) and, with ``stdout``, print it there."""
    text = json.dumps(finite(data), indent=2, default=str, allow_nan=False) + "\n"
    if path is not None:
        write_text(path, text)
        wrote(path)
    if stdout:
        typer.echo(text, nl=False)


def write_text(path: Path, text: str) -> None:
    """Write a file the user named with ``--out`` atomically, never through a symbolic link;
    failing is one usage error line saying so."""
    files.write_atomic(path, text, "output", "out")
