"""The typer application, the options every command shares, and the entry point's error handling.

This module imports typer and the standard library only, so ``onsite --help`` is fast: command
modules import the library inside their commands. The names shown in help texts are kept here
(a test checks them against the library's registries).
"""

from __future__ import annotations

import contextlib
import errno
import os
import sys
from typing import Annotated, Any

import typer

CONVENTIONS = """\
Conventions, the same in every command: --json prints the result as one JSON object on stdout
(tables, progress and notes go elsewhere); --out PATH is the file or folder the command writes
(its help says which); --planner NAME picks one planner, and the comparing commands (bench exp1,
bench efficiency) take a comma-separated list under --planner or --planners; --knowledge takes
learned, learned:VISITS, paper_tables or a knowledge file or folder; --seed N is 0 or more.
Bad input ends with one line on stderr (error: ...) and exit code 2.
"""

app = typer.Typer(
    name="onsite",
    help="Multi-robot task planning with distributed on-site knowledge.",
    epilog=CONVENTIONS,
    no_args_is_help=True,
    add_completion=False,
    pretty_exceptions_enable=False,
    rich_markup_mode=None,
)
knowledge_app = typer.Typer(help="Show and plot the robots' on-site knowledge.", no_args_is_help=True,
                            rich_markup_mode=None)
app.add_typer(knowledge_app, name="knowledge")

PLANNER_NAMES = ("grounded", "random", "optimal", "paper", "commonsense", "hybrid")
DEFAULT_PLANNER = "hybrid"
DEFAULT_KNOWLEDGE = "learned"
DEFAULT_SCENARIO = "paper_house"
FAULT_FORMS = "ROBOT:halt-after-pick, ROBOT:halt-at-step:N, ROBOT:block:ROOM"
MAX_SEED = 2**32 - 1

ScenarioOpt = Annotated[str, typer.Option("--scenario", metavar="NAME|PATH",
                                          help="Built-in scenario name or YAML path.")]
KnowledgeOpt = Annotated[str, typer.Option(
    "--knowledge", metavar="SET",
    help="learned, learned:VISITS (weak knowledge), paper_tables, or a knowledge JSON file or folder.")]
JsonFlag = Annotated[bool, typer.Option("--json", help="Print the result as one JSON object on stdout.")]
PlannerOpt = Annotated[str, typer.Option("--planner", metavar="NAME",
                                         help=f"One of: {', '.join(PLANNER_NAMES)}.")]
FaultOpt = Annotated[list[str] | None, typer.Option("--fault", metavar="ROBOT:KIND",
                                                    help=f"Inject a fault (repeatable): {FAULT_FORMS}.")]


def seed_option(what: str) -> Any:
    """A ``--seed`` option (0 or more) whose help says what it seeds."""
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

