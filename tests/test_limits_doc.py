"""docs/limits.md names every limit of ``onsite.limits`` with its value, and every limit of the
modules that read files (``module.NAME``), so the page cannot fall behind the code."""

from __future__ import annotations

from pathlib import Path
from types import ModuleType

from onsite import knowledge, limits, site
from onsite.core import numbers
from onsite.fleet.run import journal
from onsite.ros import config
from onsite.spatial_concepts import bag_messages, bags, observations
from onsite.viz import runfile

PAGE = (Path(__file__).parent.parent / "docs" / "limits.md").read_text(encoding="utf-8")
READERS: dict[str, ModuleType] = {
    "site": site, "knowledge": knowledge, "observations": observations, "bag_messages": bag_messages,
    "bags": bags, "journal": journal, "runfile": runfile, "config": config,
}
"""The modules of the file readers, by the name the page gives them (one that imports another's
limit comes after it)."""


def _named(module: ModuleType) -> dict[str, float]:
    return {n: getattr(module, n) for n in dir(module)
            if n.startswith(("MAX_", "MIN_")) and isinstance(getattr(module, n), int | float)}


def _limits() -> dict[str, float]:
    found = {n: v for m in (limits, numbers) for n, v in _named(m).items()}
    assert len(found) >= 20
    return found


def _reader_limits() -> dict[str, float]:
    """Each reader module's own limits (not those it imports from ``onsite.limits`` or an
    earlier reader)."""
    seen = set(_limits().items())
    found = {}
    for alias, module in READERS.items():
        found.update({f"{alias}.{n}": v for n, v in _named(module).items() if (n, v) not in seen})
        seen.update(_named(module).items())
    assert len(found) >= 25
    return found


def _words() -> set[str]:
    """Every number-like word of the page (``1,000``, ``4e+10``)."""
    import re

    return set(re.findall(r"[\d][\d,.e+]*\d|\d", PAGE))


def test_every_limit_is_on_the_limits_page() -> None:
    assert [n for n in _limits() if f"`{n}`" not in PAGE] == []


def test_every_whole_limit_is_shown_with_its_value() -> None:
    wrong = [n for n, v in _limits().items() if isinstance(v, int) and f"{n}` = {v:,}" not in PAGE
             and f"{v:,}" not in PAGE]
    assert wrong == []


def test_every_limit_of_a_file_reader_is_on_the_page_with_its_value() -> None:
    missing = [n for n in _reader_limits() if f"`{n}`" not in PAGE]
    shown = [n for n, v in _reader_limits().items()
             if not {f"{v:,}", f"{v:g}", f"{int(v):,}" if v == int(v) else ""} & _words()]
    assert (missing, shown) == ([], [])
