"""A fleet run's edges: interrupts that end it cleanly, what the robots hold before it starts,
and the facts asked after it (robots back, the world's state) to reconcile lost calls."""

from __future__ import annotations

import asyncio
import logging
import signal
from collections.abc import Callable

from onsite.errors import UsageError
from onsite.fleet.discovery import robot_statuses
from onsite.fleet.owner import reset_world
from onsite.fleet.protocol import RobotStatus
from onsite.fleet.remote import Liveliness, Stop
from onsite.fleet.report import Facts
from onsite.fleet.session import Bridge
from onsite.fleet.world import world_state
from onsite.pipeline import RunResult

log = logging.getLogger(__name__)
INTERRUPTED = "interrupted"
"""How the note of an interrupted run starts (the command line exits 130 on it)."""


class Interrupts:
    """SIGINT and SIGTERM set ``stop`` (every call in flight is cancelled, the run ends with its
    partial result); a second signal gets its default action. ``close`` restores the handlers."""

    def __init__(self, stop: Stop) -> None:
        self.stop, self.signal = stop, ""
        self._loop = asyncio.get_running_loop()
        for sig in (signal.SIGINT, signal.SIGTERM):
            self._loop.add_signal_handler(sig, self._on, sig)

    def _on(self, sig: signal.Signals) -> None:
        if self.stop.is_set():
            self.close()
            signal.raise_signal(sig)
            return
        self.signal = sig.name
        log.warning("%s: cancelling every call in flight, then writing the partial result", sig.name)
        self.stop.set()

    def close(self) -> None:
        for sig in (signal.SIGINT, signal.SIGTERM):
            self._loop.remove_signal_handler(sig)


def interrupted_note(how: str) -> str:
    return (f"{INTERRUPTED} by {how}: every call in flight was cancelled; this is the partial "
            "result (onsite run --resume continues it)")


def is_interrupted(result: RunResult) -> bool:
    return any(n.startswith(INTERRUPTED + " by") for n in result.notes)


async def fresh_world(bridge: Bridge, fleet: str) -> None:
    """Put the fleet's simulated world back to its start; a fleet without one is refused."""
    if await reset_world(bridge, fleet) is None:
        raise UsageError(f"no simulated world answers on fleet {fleet}: a fresh start resets a "
                         "simulated world only", param="fresh")


async def holdings(bridge: Bridge, fleet: str, ids: list[str]) -> list[str]:
    """Notes for the robots that hold something before the run starts (as they report it)."""
    statuses = await robot_statuses(bridge, fleet)
    return [f"{r} holds {', '.join(s.holding)} before the run starts (as it reports)"
            for r, s in sorted(statuses.items()) if r in ids and s.holding]


async def after_the_run(bridge: Bridge, fleet: str, result: RunResult,
                        liveliness: Liveliness) -> Facts:
    """What to ask once robots halted: the halted robots that are back, and the world."""
    if not result.halted:
        return Facts()
    back: Callable[[str, RobotStatus], bool] = lambda r, s: r in result.halted  # noqa: E731
    statuses = await robot_statuses(bridge, fleet, timeout=1.0)
    return Facts(robots={r: s for r, s in statuses.items() if back(r, s) and r in liveliness.live},
                 world=await world_state(bridge, fleet, timeout=1.0))
