"""Long benchmark runs that keep their work: each finished result appended to a JSONL journal,
and a run stopped with Ctrl-C reported over what it finished."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import TypeVar

from pydantic import BaseModel

from onsite import files

T = TypeVar("T", bound=BaseModel)
R = TypeVar("R")


def journal_path(out: Path) -> Path:
    """Where the results of a run writing ``out`` are appended while it runs (``OUT.part``)."""
    return out.with_name(out.name + ".part")


def run_kept(run: Callable[[Callable[[T], None]], R], partial: Callable[[list[T]], R],
             journal: Path | None = None) -> tuple[R, bool]:
    """``run(keep)``, which calls ``keep(result)`` as each result is finished; each is appended
    to ``journal`` (one JSON line, flushed). Ctrl-C gives ``partial(finished)`` instead.
    Returns the report and whether the run was interrupted (remove the journal once the report
    is written)."""
    done: list[T] = []
    handle = None if journal is None else files.open_output(journal, "journal", "out")

    def keep(result: T) -> None:
        done.append(result)
        if handle is not None:
            handle.write(result.model_dump_json().encode("utf-8") + b"\n")
            handle.flush()

    try:
        return run(keep), False
    except KeyboardInterrupt:
        return partial(done), True
    finally:
        if handle is not None:
            handle.close()
