"""Exceptions for misuse. Expected outcomes (a failed skill, a plan with no subtasks) are values."""


class UsageError(Exception):
    """Bad input from the user (a file, a name, an option): the message says what to fix."""
