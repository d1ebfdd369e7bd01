"""One registry shape for everything made by name: planners, model backends, knowledge sets,
faults and robot backends.

An entry maps a name to a lazy ``module:attr`` target, a one-line summary and capability tags;
listing names never imports a target (so ``onsite --help`` stays fast), and an unknown name
answers with the closest known one and the full list, in one wording everywhere.
"""

from __future__ import annotations

import difflib
from collections.abc import Iterator
from dataclasses import dataclass, field
from importlib import import_module
from typing import Generic, TypeVar, cast

from onsite.errors import UsageError

T = TypeVar("T")


@dataclass(frozen=True)
class Entry:
    """A registered name: where its object lives (``module:attr``), what it is, its tags."""

    name: str
    target: str
    summary: str = ""
    tags: frozenset[str] = frozenset()


@dataclass
class Registry(Generic[T]):
    """Names of one kind (``what``: "planner", "model backend", ...) mapped to lazy targets."""

    what: str
    entries: dict[str, Entry] = field(default_factory=dict)

    def register(self, name: str, target: str, summary: str = "",
                 tags: frozenset[str] | set[str] = frozenset()) -> None:
        """Add (or replace) ``name``; ``target`` is ``module:attr``."""
        if not name or not name.replace("_", "a").replace("-", "a").isalnum():
            raise UsageError(f"{self.what} name {name!r}: use letters, digits, '_' or '-'")
        if target.count(":") != 1 or not all(target.partition(":")[::2]):
            raise UsageError(f"{self.what} {name!r}: target {target!r} must be written module:attr")
        self.entries[name] = Entry(name, target, summary, frozenset(tags))

    def names(self) -> list[str]:
        """The registered names, in registration order (nothing is imported)."""
        return list(self.entries)

    def __contains__(self, name: object) -> bool:
        return name in self.entries

    def __iter__(self) -> Iterator[Entry]:
        return iter(self.entries.values())

    def entry(self, name: str) -> Entry:
        """The entry of ``name``; an unknown name says which are known (and the closest)."""
        if name not in self.entries:
            raise UsageError(self.unknown(name))
        return self.entries[name]

    def unknown(self, name: str) -> str:
        """The one wording of an unknown name: the closest known one, then all of them."""
        close = difflib.get_close_matches(name, self.names(), n=1)
        hint = f" (did you mean {close[0]!r}?)" if close else ""
        return f"unknown {self.what} {name!r}{hint}: use one of {', '.join(self.names())}"

    def load(self, name: str) -> T:
        """Import the target of ``name``; an import that fails is a UsageError naming it."""
        found = self.entry(name)
        return cast(T, load_target(found.target, f"{self.what} {name!r}"))


def load_target(target: str, what: str) -> object:
    """Import ``module:attr``; any failure is one UsageError line naming ``what``."""
    module, _, attr = target.partition(":")
    if not module or not attr:
        raise UsageError(f"{what}: {target!r} must be written module:attr")
    try:
        obj: object = import_module(module)
        for part in attr.split("."):
            obj = getattr(obj, part)
    except Exception as err:  # an import can fail in any way; the user needs one line
        raise UsageError(f"{what}: cannot import {target} ({type(err).__name__}: {err})") from err
    return obj
