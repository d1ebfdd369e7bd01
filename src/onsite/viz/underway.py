"""A step under way: where a robot is while its call runs, before the call says how it went.

A live view hears that a step started (``StepStart``) long before it hears how it ended. Until
then a navigating robot is drawn along its path toward the target as if the call will succeed,
over the call's expected duration: the cost model's nominal seconds (the skill's duration plus,
for navigation, the door-graph metres at the robot's speed) times the robot's pace, learned from
its calls that already ended (wall seconds per nominal second: a fleet's time scale), and until
then the time scale the robot reported. When the
call ends the robot snaps to where the call really left it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from onsite.core.skills import Skill, Status
from onsite.execution.trace import RobotTrace, Step, StepStart
from onsite.planning.allocate.cost import CostModel
from onsite.site import Site
from onsite.viz.floorplan import FloorPlan
from onsite.viz.motion import Keyframe, track, zone_map

NOMINAL = CostModel()
"""The planners' nominal skill durations and speed."""


def nominal_seconds(plan: FloorPlan, site: Site, robot: str, here: str, start: StepStart) -> float:
    """What the cost model expects the call to take, in nominal seconds: the skill's duration,
    plus for navigation the door-graph metres from ``here`` to the target at the robot's speed."""
    base = NOMINAL.seconds(start.skill)
    goal = plan.resolve(robot, start.argument)
    if start.skill is not Skill.NAVIGATION or goal is None:
        return base
    zmap = zone_map(plan, plan.robots[robot].zone)
    metres = zmap.distance(here, goal) if zmap.has(here) and zmap.has(goal) else math.inf
    speed = site.robots[robot].speed or NOMINAL.speed
    return base + (metres / speed if math.isfinite(metres) else 0.0)


@dataclass
class Pace:
    """Run seconds per nominal second over the calls that ended: over the navigations (what it
    predicts), else over every call, else ``prior`` (a fleet robot's time scale; else 1)."""

    taken: dict[bool, float] = field(default_factory=lambda: {True: 0.0, False: 0.0})
    nominal: dict[bool, float] = field(default_factory=lambda: {True: 0.0, False: 0.0})
    prior: float = 1.0

    def add(self, step: Step, nominal: float) -> None:
        """Learn from a call that ended (a succeeded one: a failure may end early)."""
        if step.outcome is Status.SUCCEEDED and nominal > 0 and step.end > step.start:
            for kind in {step.skill is Skill.NAVIGATION, False}:
                self.taken[kind] += step.end - step.start
                self.nominal[kind] += nominal

    @property
    def ratio(self) -> float:
        for kind in (True, False):
            if self.nominal[kind] > 0:
                return self.taken[kind] / self.nominal[kind]
        return self.prior


@dataclass(frozen=True)
class Underway:
    """A call in progress: how it started, its nominal seconds, and the robot's keyframes up to
    its expected end (None: the call does not move the robot)."""

    start: StepStart
    nominal: float
    frames: list[Keyframe] | None


def underway(plan: FloorPlan, site: Site, robot: str, trace: RobotTrace, start: StepStart,
             pace: Pace) -> Underway:
    """The call ``start`` as it is expected to go, after the robot's steps so far."""
    frames = track(plan, robot, trace, start.start)
    nominal = nominal_seconds(plan, site, robot, frames[-1].room, start)
    if start.skill is not Skill.NAVIGATION:
        return Underway(start, nominal, None)
    end = start.start + nominal * pace.ratio
    hoped = Step(step=start.step, skill=start.skill, argument=start.argument,
                 outcome=Status.SUCCEEDED, start=start.start, end=end)
    planned = RobotTrace(steps=[*trace.steps, hoped])
    return Underway(start, nominal, track(plan, robot, planned, end))
