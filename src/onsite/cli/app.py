"""The typer application, the options every command shares, and the entry point's error handling.

This module imports typer, the standard library and ``onsite.limits`` (the seed range) only, so
``onsite --help`` is fast: command modules import the library inside their commands. The
library's names (planners, defaults, fault forms) come from ``onsite.cli.names``, read when a
command runs or shows its help.
"""

from __future__ import annotations

import contextlib
import errno
import os
import sys
from collections.abc import Callable
from typing import Annotated, Any

import typer
from typer.core import TyperCommand

from onsite.cli import names
from onsite.cli.groups import expand_groups
from onsite.limits import MAX_SEED

CONVENTIONS = """\
Conventions, the same in every command: --json prints the result as one JSON object on stdout
(tables, progress and notes go elsewhere); --out PATH is the file or folder the command writes
(its help says which); --planner NAME picks one planner, and the comparing commands (bench exp1,
bench efficiency) take a comma-separated list under --planner or --planners; --knowledge takes
learned, learned:VISITS, paper_tables or a knowledge file or folder; --seed N is a whole number
from 0 to 4294967295.
Bad input ends with one line on stderr (error: ...) and exit code 2.
"""


class OnsiteCommand(TyperCommand):
    """A command whose help names the library's names, read only when the help is shown."""

    def format_help(self, ctx: Any, formatter: Any) -> None:
        for p in self.params:
            factory = p.default
            if names.is_default_factory(factory):
                p.default = factory()
            if getattr(p, "help", None):
                p.help = names.fill_help(p.help)  # type: ignore[attr-defined]
        super().format_help(ctx, formatter)


class OnsiteTyper(typer.Typer):
    """A typer app whose commands take option groups (``onsite.cli.groups``) and fill in names."""

    def command(self, name: str | None = None, **kwargs: Any) -> Callable[[Any], Any]:
        kwargs.setdefault("cls", OnsiteCommand)
        register = super().command(name, **kwargs)

        def decorate(f: Callable[..., Any]) -> Callable[..., Any]:
            register(expand_groups(f))
            return f

        return decorate


def _version(shown: bool) -> None:
    if shown:
        from onsite import __version__

        typer.echo(f"onsite {__version__}")
        raise typer.Exit()


app = OnsiteTyper(
    name="onsite",
    help="Multi-robot task planning with distributed on-site knowledge.",
    epilog=CONVENTIONS,
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)


@app.callback()
def _root(version: Annotated[bool, typer.Option(
        "--version", is_eager=True, callback=_version, help="Print onsite's version and exit.")]
        = False) -> None:
    """Multi-robot task planning with distributed on-site knowledge."""


def sub_app(name: str, help: str, **kwargs: Any) -> OnsiteTyper:
    """A command group under ``onsite NAME``, in the same style as the app."""
    kwargs.setdefault("no_args_is_help", True)
    group = OnsiteTyper(help=help, rich_markup_mode=None, **kwargs)
    app.add_typer(group, name=name)
    return group


knowledge_app = sub_app("knowledge", "Show and plot the robots' on-site knowledge.")



def scenario_option(default: Callable[[], str]) -> Any:
    """``--scenario NAME|PATH``, by default the scenario ``default()`` names."""
    return typer.Option("--scenario", metavar="NAME|PATH", default_factory=default,
                        help="Built-in scenario name or YAML path.")


ScenarioOpt = Annotated[str, scenario_option(names.default_scenario)]
KnowledgeOpt = Annotated[str, typer.Option(
    "--knowledge", metavar="SET", default_factory=names.default_knowledge,
    help="learned, learned:VISITS (weak knowledge), paper_tables, or a knowledge JSON file or folder.")]
JsonFlag = Annotated[bool, typer.Option("--json", help="Print the result as one JSON object on stdout.")]
PlannerOpt = Annotated[str, typer.Option("--planner", metavar="NAME", default_factory=names.default_planner,
                                         help="One of: ${planners}.")]
FaultOpt = Annotated[list[str] | None, typer.Option("--fault", metavar="ROBOT:KIND",
                                                    help="Inject a fault (repeatable): ${faults}.")]


def seed_option(what: str) -> Any:
    """A ``--seed`` option (0 to ``MAX_SEED``, the range of every seed onsite reads) whose help
    says what it seeds."""
    return typer.Option("--seed", min=0, max=MAX_SEED, metavar="N", help=f"Seed {what}.")


def run_cli(args: list[str] | None = None) -> int:
    """Run the app; misuse ends with one line on stderr and exit code 2, never a traceback."""
    try:
        code = app(args=args, prog_name="onsite", standalone_mode=False)
        sys.stdout.flush()
    except typer.TyperException as err:  # the command line's own usage errors
        if type(err).__name__ == "NoArgsIsHelpError":
            err.show()  # type: ignore[attr-defined]
            return 2
        code = getattr(err, "exit_code", 2)
        return _fail(_click_message(err, sys.argv[1:] if args is None else args), code)
    except typer.Abort:
        return _fail("aborted", 130)
    except OSError as err:
        return _output_failed(err)
    except Exception as err:
        from onsite.errors import OnsiteError, UsageError

        if isinstance(err, UsageError):
            return _fail(usage_message(err), 2)
        if isinstance(err, OnsiteError):
            return _fail(str(err), 1)
        raise
    return code if isinstance(code, int) else 0


def usage_message(err: Any) -> str:
    """A library UsageError in the command line's words: its parameter becomes the flag."""
    param = getattr(err, "param", None)
    flag = f"--{param.replace('_', '-')}" if param else ""
    return f"{flag}: {err}" if flag and not str(err).startswith(flag) else str(err)


def _click_message(err: Exception, args: list[str]) -> str:
    """The parser's message in one line, naming the command's help (and the --json change)."""
    format_message = getattr(err, "format_message", None)
    msg = format_message() if callable(format_message) else str(err)
    if "unexpected extra argument" in msg and "--json" in args:
        msg += "; --json is a flag (JSON on stdout): write a file with --out FILE"
    ctx = getattr(err, "ctx", None)
    return f"{msg} (see: {ctx.command_path} --help)" if ctx is not None else msg


def _output_failed(err: OSError) -> int:
    """An output that cannot be written (a full disk, a closed pipe): one line, exit code 1."""
    if isinstance(err, ConnectionError) and not isinstance(err, BrokenPipeError):
        return _fail(f"a connection failed ({err.strerror or err})", 1)  # not an output's failure
    _silence_stdout()
    if err.errno == errno.EPIPE:
        return 1
    where = f"{err.filename}: " if err.filename else "the output: "
    return _fail(f"cannot write {where}{err.strerror or err}", 1)


def _silence_stdout() -> None:
    """Point stdout at the null device, so the exit flush cannot fail a second time."""
    with contextlib.suppress(OSError, ValueError):
        os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stdout.fileno())


def _fail(message: str, code: int) -> int:
    """Print ``error: message`` as one line on stderr; return the exit code."""
    from onsite.limits import one_line

    with contextlib.suppress(OSError):
        print(f"error: {one_line(message)}", file=sys.stderr, flush=True)
    return code

