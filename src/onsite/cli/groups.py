"""Option groups: a dataclass of typer options that a command takes as one parameter.

Declare the options once, as the fields of an ``OptionGroup`` dataclass (each field annotated
with its ``typer.Option``, its default the option's default); a command annotates one parameter
with the class, and ``expand_groups`` (applied by the app's ``command`` decorator) shows typer
the fields as the command's options and hands the command one instance built from them.
"""

from __future__ import annotations

import dataclasses
import functools
import inspect
import math
from collections.abc import Callable
from typing import Any, TypeVar, get_type_hints

import typer

from onsite.limits import MAX_DURATION

F = TypeVar("F", bound=Callable[..., Any])
KEYWORD = inspect.Parameter.KEYWORD_ONLY


MAX_SECONDS = MAX_DURATION
"""The longest wait any option takes (a day): longer is a mistake, and overflows timers."""


def number_option(*decls: str, low: float, high: float, above: bool = False, **kwargs: Any) -> Any:
    """A float option that must be finite and in [low, high] (``above``: greater than ``low``):
    the one check of every numeric option, so ``nan``, ``inf`` and ``1e12`` fail alike."""
    def check(value: float | None) -> float | None:
        if value is None:
            return None
        if not (value > low if above else value >= low) or not value <= high or not math.isfinite(value):
            least = f"> {low:g}" if above else f">= {low:g}"
            raise typer.BadParameter(f"{value:g}: give a finite number {least} and <= {high:g}")
        return value

    return typer.Option(*decls, callback=check, **kwargs)


class OptionGroup:
    """Base of the dataclasses whose fields a command takes as options (see ``expand_groups``)."""


def _is_group(annotation: object) -> bool:
    return isinstance(annotation, type) and issubclass(annotation, OptionGroup)


def _fields(group: type[OptionGroup], prefix: str) -> list[inspect.Parameter]:
    """The group's fields as keyword parameters named ``prefix__field`` (no clash with others)."""
    hints = get_type_hints(group, include_extras=True)
    return [inspect.Parameter(f"{prefix}__{f.name}", KEYWORD, annotation=hints[f.name],
                              default=inspect.Parameter.empty if f.default is dataclasses.MISSING
                              else f.default)
            for f in dataclasses.fields(group)]  # type: ignore[arg-type]


def expand_groups(command: F) -> F:
    """``command`` as typer should see it: each ``OptionGroup`` parameter replaced by its fields,
    which arrive as one instance of the group; a command without groups is returned as it is."""
    signature = inspect.signature(command, eval_str=True)
    groups = {p.name: p.annotation for p in signature.parameters.values() if _is_group(p.annotation)}
    if not groups:
        return command
    params: list[inspect.Parameter] = []
    for p in signature.parameters.values():
        params += _fields(p.annotation, p.name) if p.name in groups else [p.replace(kind=KEYWORD)]

    @functools.wraps(command)
    def run(**kwargs: Any) -> Any:
        for name, group in groups.items():
            prefix = f"{name}__"
            values = {k[len(prefix):]: kwargs.pop(k) for k in list(kwargs) if k.startswith(prefix)}
            kwargs[name] = group(**values)
        return command(**kwargs)

    run.__signature__ = signature.replace(parameters=params)  # type: ignore[attr-defined]
    run.__annotations__ = {p.name: p.annotation for p in params}
    return run  # type: ignore[return-value]
