"""Names a package offers without importing them: each loads from its module on first use.

A package's ``__init__`` keeps ``import`` fast (``onsite --help`` must not load numpy or a
language model) and still lists every name it offers (``dir()``, tab completion).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, MutableMapping
from importlib import import_module
from typing import Any


def lazy(package: str, names: Mapping[str, str], eager: MutableMapping[str, Any]
         ) -> tuple[Callable[[str], Any], Callable[[], list[str]]]:
    """The ``__getattr__`` and ``__dir__`` of ``package``: ``names`` maps a name to its module;
    ``eager`` is the package's own namespace (``globals()``)."""

    def getattr_(name: str) -> Any:
        if name in names:
            value = getattr(import_module(names[name]), name)
            eager[name] = value
            return value
        raise AttributeError(f"module {package!r} has no attribute {name!r}")

    def dir_() -> list[str]:
        return sorted({*eager, *names})

    return getattr_, dir_
