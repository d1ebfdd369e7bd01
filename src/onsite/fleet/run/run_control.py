"""A fleet run's edges: a fresh world, what the robots hold before it starts, and the facts
asked after it (robots back, the world's state) to reconcile lost calls."""

from __future__ import annotations

import logging
from collections.abc import Callable

from onsite.errors import UsageError
from onsite.fleet.run.remote import Liveliness
from onsite.fleet.run.report import Facts
from onsite.fleet.security.owner import reset_world
from onsite.fleet.wire.discovery import robot_statuses
from onsite.fleet.wire.protocol import RobotStatus
from onsite.fleet.wire.session import Bridge
from onsite.fleet.world.world_process import world_state
from onsite.runs import RunResult

log = logging.getLogger(__name__)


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


async def left_over(bridge: Bridge, fleet: str) -> list[str]:
    """A note when the fleet's simulated world is not at its start: earlier runs moved objects
    (what they delivered stays delivered); none for a fleet without a simulated world."""
    state = await world_state(bridge, fleet, timeout=1.0)
    if state is None or not sum(state.applied.values()):
        return []
    delivered = ", ".join(sorted(state.delivered)) or "nothing"
    return [f"the simulated world is as earlier runs left it ({sum(state.applied.values())} "
            f"skill call(s) applied; delivered: {delivered}); a fresh world starts over"]


async def after_the_run(bridge: Bridge, fleet: str, result: RunResult,
                        liveliness: Liveliness) -> Facts:
    """What to ask once robots halted: the halted robots that are back, and the world."""
    if not result.halted:
        return Facts()
    back: Callable[[str, RobotStatus], bool] = lambda r, s: r in result.halted  # noqa: E731
    statuses = await robot_statuses(bridge, fleet, timeout=1.0)
    return Facts(robots={r: s for r, s in statuses.items() if back(r, s) and r in liveliness.live},
                 world=await world_state(bridge, fleet, timeout=1.0))
