"""The simulated world as a process: the ground truth every simulated robot process acts on.

One world holds where each object is, so two robots sharing a room cannot both pick the same
object. A robot process sends each skill call to ``world/act`` and gets the simulated outcome
(with its duration in simulated seconds); it then takes ``duration x time scale`` wall seconds
to report it. Robot bodies (room, hands) live here too, as a simulator holds robot models.
"""

from __future__ import annotations

import asyncio
import logging
from collections.abc import Callable
from typing import Any

from onsite.core.skills import Outcome, Skill, SkillCall
from onsite.execution.backend import RobotBackend
from onsite.fleet.protocol import ActRequest, WorldState, world_key
from onsite.fleet.session import Bridge, Endpoints, close_session, open_session, text
from onsite.scenario import Scenario
from onsite.sim.faults import Fault
from onsite.sim.household import SimulatedHousehold, SimulatedRobot

log = logging.getLogger(__name__)


class World:
    """The household's truth and one simulated body per robot; every act is atomic."""

    def __init__(self, scenario: Scenario, seed: int = 0, faults: list[Fault] | None = None):
        self.scenario, self.seed, self.faults = scenario, seed, list(faults or [])
        self.reset()

    def reset(self) -> None:
        """Put every object back in its room and every robot at its start."""
        self.household = SimulatedHousehold(self.scenario, seed=self.seed, faults=self.faults)
        self.bodies: dict[str, SimulatedRobot] = {}

    def join(self, robot: str) -> None:
        """A robot process (re)starts: a fresh body at its start room (what it carried stays lost)."""
        self.bodies[robot] = self.household.robot(robot)

    def act(self, request: ActRequest) -> Outcome:
        """Apply one skill call to the world; unknown robots are refused."""
        if request.robot not in self.scenario.robots:
            return Outcome.failure(f"{request.robot} is not a robot of {self.scenario.name}",
                                   halted=True)
        body = self.bodies.get(request.robot)
        if body is None:
            self.join(request.robot)
            body = self.bodies[request.robot]
        return body.act(request.call)

    def state(self) -> WorldState:
        h = self.household
        return WorldState(scenario=self.scenario.name, location=dict(h.location),
                          delivered=list(h.delivered),
                          calls={r: b.calls for r, b in self.bodies.items()})


def serve_world(bridge: Bridge, fleet: str, world: World) -> Any:
    """Declare the world's queryables and its liveliness token; returns the token."""
    async def on_act(query: Any) -> None:
        outcome = world.act(ActRequest.model_validate_json(text(query.payload)))
        query.reply(world_key(fleet, "act"), outcome.model_dump_json())

    async def on_join(query: Any) -> None:
        world.join(text(query.payload))
        query.reply(world_key(fleet, "join"), world.state().model_dump_json())

    async def on_state(query: Any) -> None:
        query.reply(world_key(fleet, "state"), world.state().model_dump_json())

    async def on_reset(query: Any) -> None:
        world.reset()
        query.reply(world_key(fleet, "reset"), world.state().model_dump_json())

    for leaf, handler in (("act", on_act), ("join", on_join), ("state", on_state),
                          ("reset", on_reset)):
        bridge.queryable(world_key(fleet, leaf), handler)
    return bridge.session.liveliness().declare_token(world_key(fleet, "alive"))


async def world_state(bridge: Bridge, fleet: str, timeout: float = 2.0) -> WorldState | None:
    """The world's ground truth, or None when no world answers."""
    replies = await bridge.get(world_key(fleet, "state"), timeout=timeout)
    return WorldState.model_validate_json(replies[0][1]) if replies else None


class WorldBackend(RobotBackend):
    """A robot's simulated body in the world process, in real time scaled by ``time_scale``."""

    def __init__(self, bridge: Bridge, fleet: str, robot: str, time_scale: float = 1.0,
                 sleep: Callable[[float], Any] = asyncio.sleep):
        self.bridge, self.fleet, self.robot = bridge, fleet, robot
        self.time_scale, self._sleep = time_scale, sleep

    async def setup(self) -> None:
        """Join the world (a fresh body at the start room)."""
        if not await self.bridge.get(world_key(self.fleet, "join"), payload=self.robot):
            log.warning("%s: no world process answers on fleet %s", self.robot, self.fleet)

    async def execute(self, call: SkillCall) -> Outcome:
        request = ActRequest(robot=self.robot, call=call)
        replies = await self.bridge.get(world_key(self.fleet, "act"), payload=request.model_dump_json())
        if not replies:
            return Outcome.failure("the simulated world does not answer", halted=True)
        outcome = Outcome.model_validate_json(replies[0][1])
        await self._sleep(max(outcome.duration, 0.0) * self.time_scale)
        return outcome


def expected_durations(scenario: Scenario, robot: str) -> dict[Skill, float]:
    """Upper bounds of each skill's simulated duration for ``robot`` (for call deadlines)."""
    from onsite.maps import ZoneMap

    settings = scenario.simulator
    zmap = ZoneMap.for_robot(scenario.site, robot)
    rooms = scenario.site.zone_of(robot).rooms
    far = max((zmap.distance(a, b) for a in rooms for b in rooms
               if zmap.distance(a, b) != float("inf")), default=0.0)
    out = {s: settings.durations.get(s, 0.0) for s in Skill}
    out[Skill.NAVIGATION] += far / settings.speed
    return out


async def run_world(scenario: Scenario, endpoints: Endpoints, fleet: str = "default", seed: int = 0,
                    faults: list[Fault] | None = None, stop: asyncio.Event | None = None) -> None:
    """Serve the world until ``stop`` is set (or SIGTERM/SIGINT); refuses a second world."""
    from onsite.errors import UsageError
    from onsite.fleet.robot_process import stop_on_signals

    session = open_session(endpoints)
    bridge = Bridge(session, asyncio.get_running_loop())
    try:
        if await bridge.get(world_key(fleet, "alive"), liveliness=True, timeout=1.0):
            raise UsageError(f"a world process is already live on fleet {fleet}; stop it first")
        token = serve_world(bridge, fleet, World(scenario, seed=seed, faults=faults))
        await (stop or stop_on_signals()).wait()
        token.undeclare()
    finally:
        bridge.close()
        close_session(session)
