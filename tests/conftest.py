"""Test-wide settings: caches go to a temporary folder, never the user's."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))


@pytest.fixture(autouse=True)
def _isolated_cache(tmp_path_factory: pytest.TempPathFactory, monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("ONSITE_CACHE_DIR", str(tmp_path_factory.getbasetemp() / "cache"))


@pytest.fixture(autouse=True)
def _embedded_model_only_when_slow(request: pytest.FixtureRequest,
                                   monkeypatch: pytest.MonkeyPatch) -> None:
    """Tests not marked ``slow`` run as on a machine without the embedded weights."""
    if request.node.get_closest_marker("slow") is None:
        monkeypatch.setenv("ONSITE_EMBEDDED", "off")
