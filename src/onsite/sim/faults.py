"""Injected faults for the simulator: ``ROBOT:halt-after-pick``, ``ROBOT:halt-at-step:N``,
``ROBOT:block:ROOM``."""

from __future__ import annotations

import re
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

from onsite.errors import UsageError
from onsite.limits import one_line

if TYPE_CHECKING:
    from onsite.scenario import Scenario

FAULT_FORMS = "ROBOT:halt-after-pick, ROBOT:halt-at-step:N, ROBOT:block:ROOM"
MAX_FAULT_STEP = 100_000


@dataclass(frozen=True)
class Fault:
    """One fault on one robot; ``halt-at-step:N`` halts the robot at its N-th skill call."""

    robot: str
    kind: Literal["halt-after-pick", "halt-at-step", "block"]
    arg: str = ""

    @property
    def step(self) -> int:
        """The step a ``halt-at-step`` fault halts at (1 = before the first skill call)."""
        return int(self.arg)


def parse_fault(spec: str, robots: Sequence[str] | Mapping[str, Sequence[str]]) -> Fault:
    """Parse a fault spec; a malformed one names the known forms.

    ``robots`` lists the robot ids, or maps each to the rooms of its zone: then a blocked
    room must be one of them.
    """
    parts = spec.split(":")
    if len(parts) < 2 or parts[0] not in robots:
        known = ", ".join(robots)
        raise UsageError(one_line(f"bad fault {spec!r}: use {FAULT_FORMS} with ROBOT one of {known}"))
    robot, kind, rest = parts[0], parts[1], parts[2:]
    if kind == "halt-after-pick" and not rest:
        return Fault(robot, "halt-after-pick")
    if kind == "halt-at-step" and len(rest) == 1:
        return Fault(robot, "halt-at-step", str(_step(spec, rest[0])))
    if kind == "block" and len(rest) == 1:
        if isinstance(robots, Mapping) and rest[0] not in robots[robot]:
            rooms = ", ".join(robots[robot])
            raise UsageError(one_line(f"bad fault {spec!r}: {rest[0]!r} is not a room of {robot}'s "
                                      f"zone; block one of {rooms}"))
        return Fault(robot, "block", rest[0])
    raise UsageError(one_line(f"bad fault {spec!r}: use {FAULT_FORMS}"))


def _step(spec: str, text: str) -> int:
    """N of ``halt-at-step:N``: a whole number from 1 (ASCII digits only)."""
    if not re.fullmatch(r"[0-9]{1,7}", text) or not 1 <= int(text) <= MAX_FAULT_STEP:
        raise UsageError(one_line(f"bad fault {spec!r}: N of halt-at-step:N is the step to halt at, "
                                  f"a whole number from 1 to {MAX_FAULT_STEP:,}"))
    return int(text)


def parse_faults(specs: Sequence[str], scenario: Scenario) -> list[Fault]:
    """Parse ``--fault`` specs for ``scenario``: robots and blocked rooms checked against its zones."""
    rooms = {robot: scenario.zone_of(robot).rooms for robot in scenario.robots}
    return [parse_fault(spec, rooms) for spec in specs]
