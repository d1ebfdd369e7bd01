"""The robot backend interface: one method that executes one skill call.

A simulated robot (``onsite.sim``) implements it; a ROS robot can implement the same method
by sending the call to its behaviour engine and waiting for succeeded/failed.
"""

from __future__ import annotations

from abc import ABC, abstractmethod

from onsite.execution.skills import Outcome, SkillCall


class RobotBackend(ABC):
    """Executes skill calls on one robot; connecting happens in ``setup()``, not the constructor."""

    robot: str

    def setup(self) -> None:  # noqa: B027  (optional hook, not abstract)
        """Connect to the robot (nothing to do for a simulated one)."""

    @abstractmethod
    def execute(self, call: SkillCall) -> Outcome:
        """Run one skill call to its end and say how it went and how long it took."""
