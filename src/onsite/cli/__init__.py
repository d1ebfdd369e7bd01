"""The command line. The library never imports this package."""

from __future__ import annotations

import logging
import sys

# the command modules register on import
from onsite.cli import (  # noqa: F401
    bench,
    bench_ambiguous,
    bench_exp2,
    bench_fleet,
    bench_learning,
    calibrate,
    fleet,
    fleet_keys,
    learn,
    models,
    prompts,
    robot,
    ros,
    ros2,
    run,
    scenarios_cli,
    serve,
    tasks,
    view,
)
from onsite.cli.app import app, run_cli

__all__ = ["app", "main", "run_cli"]


def main() -> None:
    """Entry point: misuse ends with one line on stderr and exit code 2, never a traceback."""
    logging.basicConfig(level=logging.WARNING, format="%(levelname)s: %(message)s")
    sys.exit(run_cli())
