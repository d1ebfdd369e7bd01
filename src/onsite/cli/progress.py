"""Progress on the terminal: a stage line for long commands and a bar for benchmark grids.

Both draw on stderr, and only when stderr is a terminal, so stdout stays clean (``--json``)
and captured output never holds spinner frames.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager

from rich.console import Console

Show = Callable[[str], None]


def stderr_console() -> Console:
    """A console on stderr."""
    return Console(stderr=True)


@contextmanager
def stages(console: Console | None = None) -> Iterator[Show]:
    """A transient status line on stderr; yields ``show(text)`` that names the current stage."""
    err = console or stderr_console()
    if not err.is_terminal:
        yield lambda text: None
        return
    with err.status("starting", spinner="dots") as status:
        yield lambda text: status.update(text)


@contextmanager
def progress_bar(what: str, console: Console | None = None) -> Iterator[Callable[[int, int], None]]:
    """A transient progress bar on stderr; yields the ``progress(done, total)`` callback."""
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    err = console or stderr_console()
    columns = (TextColumn(what), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn())
    with Progress(*columns, console=err, transient=True, disable=not err.is_terminal) as bar:
        task = bar.add_task(what, total=None)
        yield lambda done, total: bar.update(task, completed=done, total=total)
