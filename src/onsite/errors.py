"""Exceptions for misuse and for failing models, under one root (``OnsiteError``).

Expected outcomes (a failed skill, a plan with no subtasks) are values, not exceptions.
"""

from pydantic import ValidationError


class OnsiteError(Exception):
    """The root of every error onsite raises on purpose; the message says what to do next."""


class UsageError(OnsiteError):
    """Bad input from the user (a file, a name, an option): the message says what to fix."""


def first_problem(err: ValidationError, top: str = "top level") -> tuple[str, str]:
    """Where the first validation problem is (dotted path) and what pydantic said of it."""
    first = err.errors()[0]
    return ".".join(str(p) for p in first["loc"]) or top, str(first["msg"])
