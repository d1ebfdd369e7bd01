"""The command line. The library never imports this package."""

from __future__ import annotations

import logging
import sys

import typer

from onsite.cli import bench, bench_ambiguous, bench_fleet, bench_learning, fleet, learn, models, prompts, robot, run, scenarios_cli, view  # noqa: F401  (commands register on import)
from onsite.cli.app import app
from onsite.errors import UsageError


def main() -> None:
    """Entry point: misuse ends with one line on stderr and exit code 2, never a traceback."""
    logging.basicConfig(level=logging.WARNING, format="%(levelname)s: %(message)s")
    try:
        app()  # click reports its own usage errors with exit code 2
    except UsageError as err:
        typer.echo(f"error: {err}", err=True)
        sys.exit(2)
