"""Injected faults for the simulator: ``ROBOT:halt-after-pick``, ``ROBOT:block:ROOM``."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Literal

from onsite.errors import UsageError

FAULT_FORMS = "ROBOT:halt-after-pick, ROBOT:halt-at-step:N, ROBOT:block:ROOM"


@dataclass(frozen=True)
class Fault:
    """One fault on one robot."""

    robot: str
    kind: Literal["halt-after-pick", "halt-at-step", "block"]
    arg: str = ""


def parse_fault(spec: str, robots: list[str]) -> Fault:
    """Parse a fault spec; a malformed one names the known forms."""
    parts = spec.split(":")
    if len(parts) < 2 or parts[0] not in robots:
        raise UsageError(f"bad fault {spec!r}: use {FAULT_FORMS} with ROBOT one of {', '.join(robots)}")
    robot, kind, rest = parts[0], parts[1], parts[2:]
    if kind == "halt-after-pick" and not rest:
        return Fault(robot, "halt-after-pick")
    if kind == "halt-at-step" and len(rest) == 1 and rest[0].isdigit():
        return Fault(robot, "halt-at-step", rest[0])
    if kind == "block" and len(rest) == 1:
        return Fault(robot, "block", rest[0])
    raise UsageError(f"bad fault {spec!r}: use {FAULT_FORMS}")
