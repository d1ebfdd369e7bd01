"""No import circle anywhere in the package: not between layers (the contracts in pyproject.toml)
and not between two files of one room either, counting imports inside functions."""

from __future__ import annotations

from pathlib import Path

import grimp
import numpy as np
import pytest
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components


def import_circles(package: str) -> list[list[str]]:
    """Every set of modules that import each other round a circle (strongly connected)."""
    graph = grimp.build_graph(package)
    modules = sorted(graph.modules)
    index = {m: i for i, m in enumerate(modules)}
    pairs = [(index[m], index[d]) for m in modules for d in graph.find_modules_directly_imported_by(m)
             if d in index]
    rows, cols = zip(*pairs, strict=True) if pairs else ((), ())
    matrix = csr_matrix((np.ones(len(pairs)), (rows, cols)), shape=(len(modules), len(modules)))
    _, labels = connected_components(matrix, directed=True, connection="strong")
    groups: dict[int, list[str]] = {}
    for module, label in zip(modules, labels, strict=True):
        groups.setdefault(int(label), []).append(module)
    return [g for g in groups.values() if len(g) > 1]


def test_no_two_modules_import_each_other_round_a_circle() -> None:
    assert import_circles("onsite") == []


def test_a_circle_would_be_found(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    pkg = tmp_path / "circular"
    pkg.mkdir()
    (pkg / "__init__.py").write_text("")
    (pkg / "a.py").write_text("def f():\n    from circular import b\n")
    (pkg / "b.py").write_text("import circular.a\n")
    monkeypatch.syspath_prepend(str(tmp_path))
    assert import_circles("circular") == [["circular.a", "circular.b"]]
