"""Exceptions for misuse and for failing models, under one root (``OnsiteError``).

Expected outcomes (a failed skill, a plan with no subtasks) are values, not exceptions.
"""

from pydantic import ValidationError


class OnsiteError(Exception):
    """The root of every error onsite raises on purpose; the message says what to do next."""


class UsageError(OnsiteError):
    """Bad input from the user (a file, a name, an option): the message says what to fix.

    ``param`` names the parameter at fault in the library's words (``model``, ``time_scale``);
    the command line turns it into its flag (``--model``), so library messages never name flags.
    """

    def __init__(self, message: str, *, param: str | None = None):
        super().__init__(message)
        self.param = param


def first_problem(err: ValidationError, top: str = "top level") -> tuple[str, str]:
    """Where the first validation problem is (dotted path) and what pydantic said of it."""
    first = err.errors()[0]
    return ".".join(str(p) for p in first["loc"]) or top, str(first["msg"])
