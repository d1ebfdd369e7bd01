"""Injected faults for the simulator: ``ROBOT:halt-after-pick``, ``ROBOT:halt-at-step:N``,
``ROBOT:block:ROOM``; the kinds are registered (``FAULTS``), each with the parser of its form."""

from __future__ import annotations

import re
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Literal

from onsite.errors import UsageError
from onsite.registry import Registry

if TYPE_CHECKING:
    from onsite.scenario import Scenario

MAX_FAULT_STEP = 100_000
Robots = Sequence[str] | Mapping[str, Sequence[str]]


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


FaultParser = Callable[[str, str, list[str], Robots], Fault]
"""Makes a fault from its spec, its robot, the parts after the kind, and the robots."""

FAULTS: Registry[FaultParser] = Registry("fault")
FAULTS.register("halt-after-pick", "onsite.sim.faults:halt_after_pick",
                "the robot halts for good after its first pick")
FAULTS.register("halt-at-step", "onsite.sim.faults:halt_at_step",
                "the robot halts at its N-th skill call (1 = before the first)")
FAULTS.register("block", "onsite.sim.faults:block", "ROOM of the robot's zone cannot be entered")
_ARGS = {"halt-after-pick": "", "halt-at-step": ":N", "block": ":ROOM"}


def fault_forms() -> list[str]:
    """Every fault form (``ROBOT:halt-after-pick``, ...), for help texts; nothing is imported."""
    return [f"ROBOT:{name}{_ARGS.get(name, '')}" for name in FAULTS.names()]


FAULT_FORMS = ", ".join(fault_forms())


def parse_fault(spec: str, robots: Robots) -> Fault:
    """Parse a fault spec; a malformed one names the known forms.

    ``robots`` lists the robot ids, or maps each to the rooms of its zone: then a blocked
    room must be one of them.
    """
    parts = spec.split(":")
    if len(parts) < 2 or parts[0] not in robots:
        known = ", ".join(robots)
        raise _bad(spec, f"use {FAULT_FORMS} with ROBOT one of {known}")
    robot, kind, rest = parts[0], parts[1], parts[2:]
    if kind not in FAULTS:
        raise _bad(spec, f"{FAULTS.unknown(kind)}; write {FAULT_FORMS}")
    return FAULTS.load(kind)(spec, robot, rest, robots)


def halt_after_pick(spec: str, robot: str, rest: list[str], robots: Robots) -> Fault:
    """``ROBOT:halt-after-pick``."""
    if rest:
        raise _bad(spec, f"use {FAULT_FORMS}")
    return Fault(robot, "halt-after-pick")


def halt_at_step(spec: str, robot: str, rest: list[str], robots: Robots) -> Fault:
    """``ROBOT:halt-at-step:N``, N a whole number from 1 (ASCII digits only)."""
    if len(rest) != 1:
        raise _bad(spec, f"use {FAULT_FORMS}")
    if not re.fullmatch(r"[0-9]{1,7}", rest[0]) or not 1 <= int(rest[0]) <= MAX_FAULT_STEP:
        raise _bad(spec, "N of halt-at-step:N is the step to halt at, a whole number from 1 to "
                         f"{MAX_FAULT_STEP:,}")
    return Fault(robot, "halt-at-step", str(int(rest[0])))


def block(spec: str, robot: str, rest: list[str], robots: Robots) -> Fault:
    """``ROBOT:block:ROOM``; ROOM one of the robot's zone when the zones are known."""
    if len(rest) != 1:
        raise _bad(spec, f"use {FAULT_FORMS}")
    if isinstance(robots, Mapping) and rest[0] not in robots[robot]:
        rooms = ", ".join(robots[robot])
        raise _bad(spec, f"{rest[0]!r} is not a room of {robot}'s zone; block one of {rooms}")
    return Fault(robot, "block", rest[0])


def _bad(spec: str, why: str) -> UsageError:
    """A malformed fault spec, in one line (``limits`` loads pydantic's types: only on error)."""
    from onsite.limits import one_line

    return UsageError(one_line(f"bad fault {spec!r}: {why}"), param="fault")


def parse_faults(specs: Sequence[str], scenario: Scenario) -> list[Fault]:
    """Parse fault specs for ``scenario``: robots and blocked rooms checked against its zones."""
    rooms = {robot: scenario.zone_of(robot).rooms for robot in scenario.robots}
    return [parse_fault(spec, rooms) for spec in specs]
