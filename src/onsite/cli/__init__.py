"""The command line. The library never imports this package."""

from __future__ import annotations

import logging
import sys

from onsite.cli import bench, bench_ambiguous, bench_fleet, bench_learning, fleet, learn, models, prompts, robot, run, scenarios_cli, view  # noqa: F401  (commands register on import)
from onsite.cli.app import app, run_cli

__all__ = ["app", "main"]


def main() -> None:
    """Entry point: misuse ends with one line on stderr and exit code 2, never a traceback."""
    logging.basicConfig(level=logging.WARNING, format="%(levelname)s: %(message)s")
    sys.exit(run_cli())
