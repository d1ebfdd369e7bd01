"""Progress on the terminal: a stage line for long commands and a bar for benchmark grids.

Both draw on stderr, and only when stderr is a terminal, so stdout stays clean (``--json``)
and captured output never holds spinner frames.
"""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from typing import TYPE_CHECKING

from rich.console import Console

from onsite.planning.planners.wrapper import PlannerWrapper

if TYPE_CHECKING:
    from onsite.context import PlanningContext
    from onsite.planning import Allocation, Decomposition, Execution, PlannerProtocol
    from onsite.planning.types import Subtask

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


class WatchedPlanner(PlannerWrapper):
    """A planner that names each stage it enters (decompose, allocate, execute) before running it."""

    def __init__(self, planner: PlannerProtocol, show: Show):
        super().__init__(planner)
        self._show = show

    def decompose(self, instruction: str, ctx: PlanningContext) -> Decomposition:
        self._show(f"{self.name}: decomposing the instruction")
        return super().decompose(instruction, ctx)

    def allocate(self, subtasks: list[Subtask], ctx: PlanningContext) -> Allocation:
        self._show(f"{self.name}: allocating {len(subtasks)} subtask(s)")
        return super().allocate(subtasks, ctx)

    def execution(self, ctx: PlanningContext, decomposition: Decomposition, allocation: Allocation,
                  adapt: bool) -> Execution:
        self._show(f"{self.name}: executing (robots run their skills; simulated time)")
        return super().execution(ctx, decomposition, allocation, adapt)
