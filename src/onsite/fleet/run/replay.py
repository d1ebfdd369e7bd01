"""Resuming a journaled run: its plan is the run's given plan (``RunSpec.given``); its
completed calls are answered from the journal.

Each robot's calls are replayed in order: while the run asks the same call as the journal, a
call with a recorded outcome is answered from it (nothing runs), and a call sent but never
answered is sent again under its own id (the robot, or the world, answers it from its record
if it ran: never twice). The first call that differs ends the replay for that robot.
"""

from __future__ import annotations

from collections import deque

from onsite.core.skills import Outcome, SkillCall
from onsite.execution.backend import RobotBackend
from onsite.fleet.run.journal import Recorded
from onsite.fleet.run.remote import RemoteRobotBackend


class ReplayBackend(RobotBackend):
    """A remote robot whose journaled calls are answered from the journal first."""

    def __init__(self, remote: RemoteRobotBackend, recorded: list[Recorded]) -> None:
        self.remote, self.robot = remote, remote.robot
        self.left: deque[Recorded] = deque(recorded)
        self.replayed = 0

    async def execute(self, call: SkillCall) -> Outcome:
        if self.left and self.left[0].call == call:
            done = self.left.popleft()
            if done.outcome is not None:
                self.replayed += 1
                return done.outcome.model_copy(update={"duration": 0.0})
            return await self.remote.execute_as(done.id, call)
        self.left.clear()
        return await self.remote.execute(call)

    async def cancel(self) -> None:
        await self.remote.cancel()
