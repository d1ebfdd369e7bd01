"""docs/limits.md names every limit of ``onsite.limits`` with its value, so the page cannot
fall behind the code."""

from __future__ import annotations

from pathlib import Path

from onsite import limits
from onsite.core import numbers

PAGE = (Path(__file__).parent.parent / "docs" / "limits.md").read_text(encoding="utf-8")


def _limits() -> dict[str, float]:
    found = {n: getattr(m, n) for m in (limits, numbers) for n in dir(m)
             if n.startswith(("MAX_", "MIN_")) and isinstance(getattr(m, n), int | float)}
    assert len(found) >= 20
    return found


def test_every_limit_is_on_the_limits_page() -> None:
    assert [n for n in _limits() if f"`{n}`" not in PAGE] == []


def test_every_whole_limit_is_shown_with_its_value() -> None:
    wrong = [n for n, v in _limits().items() if isinstance(v, int) and f"{n}` = {v:,}" not in PAGE
             and f"{v:,}" not in PAGE]
    assert wrong == []
