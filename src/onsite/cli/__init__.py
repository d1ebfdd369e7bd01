"""The command line. The library never imports this package."""

from __future__ import annotations

import sys

import typer

from onsite.cli import learn, models, run  # noqa: F401  (commands register on import)
from onsite.cli.app import app
from onsite.errors import UsageError


def main() -> None:
    """Entry point: run the app; misuse ends with one line on stderr and exit code 2."""
    try:
        app(standalone_mode=False)
    except UsageError as err:
        typer.echo(f"error: {err}", err=True)
        sys.exit(2)
    except typer.Abort:
        typer.echo("aborted", err=True)
        sys.exit(130)
    except SystemExit:
        raise
    except Exception as err:  # click usage errors carry their own exit code
        import click

        if isinstance(err, click.ClickException):
            err.show()
            sys.exit(2)
        raise
