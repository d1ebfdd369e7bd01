"""The front door: what extending onsite needs, loaded on first use and listed by dir()."""

from __future__ import annotations

import subprocess
import sys

import pytest

import onsite
import onsite.planning


@pytest.mark.parametrize("package", [onsite, onsite.planning])
def test_every_offered_name_loads_and_is_listed(package: object) -> None:
    names = package.__all__  # type: ignore[attr-defined]
    assert all(getattr(package, n) is not None for n in names)
    assert set(names) <= set(dir(package))


def test_extending_needs_nothing_else() -> None:
    for name in ("Planner", "PlanningContext", "RobotView", "register_planner", "WallClock",
                 "SimulatedClock", "Subtask", "Assignment", "Decomposition", "PlannerEvent",
                 "FailureKind", "Note", "Plan"):
        assert name in dir(onsite)
    assert issubclass(onsite.planning.GroundedPlanner, onsite.Planner)


def test_an_unknown_name_is_an_attribute_error() -> None:
    with pytest.raises(AttributeError, match="no attribute 'Plannr'"):
        _ = onsite.Plannr


def _loaded_after(statement: str) -> set[str]:
    code = f"import sys; {statement}; print(' '.join(sys.modules))"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return set(out.stdout.split())


def test_listing_the_planners_imports_no_planner() -> None:
    loaded = _loaded_after("from onsite.planning import planner_names; planner_names()")
    assert not loaded & {"numpy", "onsite.language", "onsite.planning.planners.base",
                         "onsite.planning.planners.grounded"}


def test_import_onsite_is_light() -> None:
    loaded = _loaded_after("import onsite")
    assert not loaded & {"numpy", "onsite.language", "onsite.planning", "onsite.pipeline"}
