"""One ROS 2 action server seen from the robot: send a goal, await its result while the server
is in the graph, cancel it (``cancel_goal_async``) on a deadline or a cancel."""

from __future__ import annotations

import asyncio
import importlib
import time
from collections.abc import Callable
from typing import Any

from onsite.core.skills import Outcome
from onsite.ros2.runtime import in_thread, settled

STATUS = {0: "UNKNOWN", 1: "ACCEPTED", 2: "EXECUTING", 3: "CANCELING", 4: "SUCCEEDED",
          5: "CANCELED", 6: "ABORTED"}
"""action_msgs/msg/GoalStatus codes by name."""
SUCCEEDED = 4
CANCEL_WAIT = 2.0
"""Seconds a cancelled goal's server is given to answer the cancel request."""


def gone(what: str) -> Outcome:
    """The outcome of a call whose server left the ROS 2 graph: the robot is halted."""
    return Outcome.failure(f"robot halted: the node serving {what} does not answer (gone from the "
                           "ROS 2 graph)", halted=True)


class ActionGoals:
    """An ``ActionClient`` for ``name`` with liveness checks every ``period`` seconds."""

    def __init__(self, node: Any, action: type[Any], name: str, period: float):
        self.name, self.period, self.action = name, period, action
        self.client: Any = importlib.import_module("rclpy.action").ActionClient(node, action, name)
        self._handle: Any = None

    async def connect(self, timeout: float) -> bool:
        """Wait up to ``timeout`` s for the server to be in the graph."""
        return bool(await in_thread(self.client.wait_for_server, timeout))

    def halted(self) -> Outcome | None:
        """A halted outcome when the server is no longer in the graph, else None."""
        return None if self.client.server_is_ready() else gone(self.name)

    async def run(self, goal: Any, timeout: float,
                  feedback: Callable[[Any], None] | None = None) -> tuple[int, Any] | Outcome:
        """The goal's final status and result, or the outcome that ended it first (rejected,
        halted, timed out: its goal cancelled); a cancelled task cancels the goal."""
        loop, deadline = asyncio.get_running_loop(), time.monotonic() + timeout
        sent = settled(self.client.send_goal_async(
            goal, feedback_callback=None if feedback is None else lambda m: feedback(m.feedback)), loop)
        handle = await self._live(sent, deadline, timeout)
        if isinstance(handle, Outcome):
            return handle
        if not handle.accepted:
            return Outcome.failure(f"{self.name}: goal rejected")
        self._handle = handle
        try:
            ended = await self._live(settled(handle.get_result_async(), loop), deadline, timeout)
        except asyncio.CancelledError:
            handle.cancel_goal_async()
            raise
        finally:
            self._handle = None
        if isinstance(ended, Outcome):
            return ended
        return int(ended.status), ended.result

    async def _live(self, work: asyncio.Future[Any], deadline: float, timeout: float) -> Any:
        """``work``'s result, checking the server every period; past the deadline the goal is
        cancelled and a timed-out outcome returned."""
        try:
            while True:
                try:
                    return await asyncio.wait_for(asyncio.shield(work), self.period)
                except TimeoutError:
                    pass
                halted = self.halted()
                if halted is not None:
                    return halted
                if time.monotonic() > deadline:
                    await self._cancel_and_wait()
                    return Outcome.failure(f"cancelled: timed out after {timeout:g} s (goal cancelled)")
        finally:
            work.cancel()

    async def _cancel_and_wait(self) -> None:
        """Cancel the goal in progress and give its server a moment to answer."""
        handle = self._handle
        if handle is None:
            return
        loop = asyncio.get_running_loop()
        asked = settled(handle.cancel_goal_async(), loop)
        try:
            await asyncio.wait_for(asked, CANCEL_WAIT)
        except (TimeoutError, Exception):
            return

    def cancel(self) -> None:
        """Cancel the goal in progress, if any."""
        if self._handle is not None:
            self._handle.cancel_goal_async()
