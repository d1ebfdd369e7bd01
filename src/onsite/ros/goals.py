"""One action server seen from the robot: send a goal, await its end while the master and the
server's node answer, preempt it with ``cancel_goal`` on a deadline or a cancel."""

from __future__ import annotations

import asyncio
import time
from typing import Any

from onsite.core.skills import Outcome
from onsite.ros.runtime import master_alive, master_uri, node_alive, publisher_uri, ros_module


def quiet_client(name: str, action: type[Any]) -> Any:
    """A ``SimpleActionClient`` that lets an earlier goal's late transitions and feedback pass in
    silence: a goal cancelled on a deadline is left (its call has already failed) and the next
    goal sent; its PREEMPTED or RECALLED status that arrives then is no longer of interest, where
    actionlib logs an ERROR for it ("Got a transition callback on a goal handle that we're not
    tracking")."""
    simple = ros_module("actionlib").SimpleActionClient

    class Quiet(simple):  # type: ignore[misc,valid-type]
        def _handle_transition(self, gh: Any) -> None:
            if gh == self.gh:
                super()._handle_transition(gh)

        def _handle_feedback(self, gh: Any, feedback: Any) -> None:
            if gh == self.gh:
                super()._handle_feedback(gh, feedback)

    return Quiet(name, action)


class GoalClient:
    """A ``SimpleActionClient`` for action ``name`` with liveness checks every ``period`` s."""

    def __init__(self, name: str, action: type[Any], period: float):
        self.name, self.period = name, period
        self.client: Any = quiet_client(name, action)
        self.server_uri: str | None = None

    async def connect(self, timeout: float) -> bool:
        """Wait for the server; remember its node to check it later."""
        found = await asyncio.to_thread(self.client.wait_for_server,
                                        ros_module("rospy").Duration(timeout))
        if found:
            self.server_uri = await asyncio.to_thread(publisher_uri, f"{self.name}/status")
        return bool(found)

    async def halted(self) -> Outcome | None:
        """A halted outcome when the master or the server's node does not answer, else None."""
        if not await asyncio.to_thread(master_alive, self.period):
            return Outcome.failure(f"robot halted: the ROS master at {master_uri()} does not "
                                   "answer", halted=True)
        uri = self.server_uri
        if uri is not None and not await asyncio.to_thread(node_alive, uri, self.period):
            return Outcome.failure(f"robot halted: the node serving {self.name} does not answer",
                                   halted=True)
        return None

    async def run(self, goal: Any, timeout: float) -> int | Outcome:
        """The goal's final state, or the outcome that ended it first (halted, timed out); a
        cancelled task preempts the goal."""
        loop = asyncio.get_running_loop()
        done: asyncio.Future[int] = loop.create_future()
        self.client.send_goal(goal, done_cb=lambda state, _result:
                              loop.call_soon_threadsafe(_settle, done, int(state)))
        try:
            return await self._await_live(done, timeout)
        except asyncio.CancelledError:
            self.client.cancel_goal()
            raise

    async def _await_live(self, done: asyncio.Future[int], timeout: float) -> int | Outcome:
        """``done``'s result, checking liveness every period; a timeout cancels the goal."""
        deadline = time.monotonic() + timeout
        try:
            while True:
                try:
                    return await asyncio.wait_for(asyncio.shield(done), self.period)
                except TimeoutError:
                    pass
                halted = await self.halted()
                if halted is not None:
                    return halted
                if time.monotonic() > deadline:
                    self.client.cancel_goal()
                    return Outcome.failure(f"timed out after {timeout:g} s (goal cancelled)")
        finally:
            done.cancel()

    def cancel(self) -> None:
        """Preempt the goal in progress, if any."""
        self.client.cancel_goal()


def _settle(future: asyncio.Future[int], state: int) -> None:
    if not future.done():
        future.set_result(state)
