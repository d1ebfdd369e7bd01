"""The simulated household: ``SimulatedHousehold`` (ground truth at run time, one backend per
robot) and the faults it injects (``parse_fault``, ``parse_faults``).

The household is imported on first use, so reading fault specs stays light.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

from onsite.sim.faults import FAULT_FORMS, Fault, fault_forms, parse_fault, parse_faults

if TYPE_CHECKING:
    from onsite.sim.household import SimulatedHousehold, SimulatedRobot

__all__ = ["FAULT_FORMS", "Fault", "SimulatedHousehold", "SimulatedRobot", "fault_forms",
           "parse_fault", "parse_faults"]


def __getattr__(name: str) -> Any:
    if name in ("SimulatedHousehold", "SimulatedRobot"):
        from onsite.sim import household

        return getattr(household, name)
    raise AttributeError(f"module 'onsite.sim' has no attribute {name!r}")
