"""The simulated world as a process: the ground truth every simulated robot process acts on.

One world holds where each object is, so two robots sharing a room cannot both pick the same
object. A robot process ``begin``s each skill call at ``world/act`` (the simulated outcome and
its duration, nothing applied yet), takes ``duration x time scale`` wall seconds, then
``complete``s it: only then is its effect applied, so a robot killed or cancelled mid-skill
leaves the world as it was. Each call id is applied at most once; an act from an incarnation
of a robot other than the one that joined last is refused (fenced). Robot bodies (room, hands)
live here too, as a simulator holds robot models.
"""

from __future__ import annotations

import asyncio
import logging
import threading
from typing import Any

from onsite.core.skills import OutcomeKind, Skill
from onsite.fleet.security.owner import check_owner, ensure_owner_token
from onsite.fleet.wire.protocol import ActReply, ActRequest, Body, WorldState, world_key
from onsite.fleet.wire.session import Bridge, Endpoints, close_session, open_session, text
from onsite.fleet.world.transactions import Ledger
from onsite.scenario import Scenario
from onsite.sim.faults import Fault
from onsite.sim.household import SimulatedHousehold, SimulatedRobot

log = logging.getLogger(__name__)


class World:
    """The household's truth and one simulated body per robot; effects apply on completion."""

    def __init__(self, scenario: Scenario, seed: int = 0, faults: list[Fault] | None = None):
        self.scenario, self.seed, self.faults = scenario, seed, list(faults or [])
        self.declared: list[Any] = []
        self.reset()

    def reset(self) -> None:
        """Put every object back in its room and every robot at its start."""
        self.household = SimulatedHousehold(self.scenario, seed=self.seed, faults=self.faults)
        self.bodies: dict[str, SimulatedRobot] = {}
        self.incarnations: dict[str, str] = {}
        self.ledger = Ledger(self.household)

    def join(self, robot: str, incarnation: str = "") -> None:
        """A robot process (re)starts: a fresh body at its start room (what it carried stays lost)."""
        self.bodies[robot] = self.household.robot(robot)
        self.incarnations[robot] = incarnation
        self.ledger.forget(robot)

    def act(self, request: ActRequest) -> ActReply:
        """Begin, complete or abort one skill call; unknown robots and fenced incarnations are refused."""
        if request.robot not in self.scenario.robots:
            return ActReply(outcome=self.ledger.refuse(
                f"{request.robot} is not a robot of {self.scenario.name}"))
        body = self.bodies.get(request.robot)
        if body is None:
            self.join(request.robot, request.incarnation)
            body = self.bodies[request.robot]
        current = self.incarnations.get(request.robot, "")
        if request.incarnation and current and request.incarnation != current:
            return ActReply(outcome=self.ledger.refuse(
                f"fenced: {request.robot} incarnation {request.incarnation} is not the live one",
                OutcomeKind.FENCED))
        outcome = self.ledger.act(body, request)
        after = self.ledger.body_after(request.id) if request.phase == "begin" else None
        now = self.body(request.robot)
        if after is not None and now is not None:  # what the body will be once it completes
            now = now.model_copy(update={"room": after[0], "held": list(after[1])})
        return ActReply(outcome=outcome, body=now)

    def body(self, robot: str) -> Body | None:
        b = self.bodies.get(robot)
        return None if b is None else Body(room=b.room, held=list(b.held),
                                           incarnation=self.incarnations.get(robot, ""))

    def state(self) -> WorldState:
        h = self.household
        return WorldState(scenario=self.scenario.name, location=dict(h.location),
                          delivered=list(h.delivered),
                          calls={r: b.calls for r, b in self.bodies.items()},
                          applied=dict(self.ledger.applied),
                          bodies={r: b for r in self.bodies if (b := self.body(r)) is not None})


def serve_world(bridge: Bridge, fleet: str, world: World) -> Any:
    """Declare the world's queryables and its liveliness token; returns the token.

    Acts are answered on Zenoh's own thread, under the world's lock (no hop to the event loop:
    a skill call's begin is the hot path); the rarer queries run on the loop, under it too.
    """
    import zenoh

    lock = threading.Lock()

    def on_act(query: Any) -> None:
        try:
            with lock:
                reply = world.act(ActRequest.model_validate_json(text(query.payload)))
            query.reply(world_key(fleet, "act"), reply.model_dump_json())
        except Exception as err:  # a bad request is answered with an error, never kills the world
            log.warning("act failed: %s", err)
            query.reply_err(str(err))
        finally:
            query.drop()

    def on_done(sample: Any) -> None:  # complete and abort: one-way, in order after the begin
        try:
            with lock:
                world.act(ActRequest.model_validate_json(text(sample.payload)))
        except Exception as err:
            log.warning("completing a call failed: %s", err)

    async def on_join(query: Any) -> None:
        robot, _, incarnation = text(query.payload).partition(" ")
        with lock:
            world.join(robot, incarnation)
            state = world.state()
        query.reply(world_key(fleet, "join"), state.model_dump_json())

    async def on_state(query: Any) -> None:
        with lock:
            state = world.state()
        query.reply(world_key(fleet, "state"), state.model_dump_json())

    owner = ensure_owner_token(fleet)

    async def on_reset(query: Any) -> None:
        check_owner(owner, text(query.payload))  # only the fleet's owner resets (else an error reply)
        with lock:
            world.reset()
            state = world.state()
        query.reply(world_key(fleet, "reset"), state.model_dump_json())

    for leaf, handler in (("join", on_join), ("state", on_state), ("reset", on_reset)):
        bridge.queryable(world_key(fleet, leaf), handler)
    world.declared = [
        bridge.session.declare_queryable(world_key(fleet, "act"),
                                         zenoh.handlers.Callback(on_act, indirect=False)),
        bridge.session.declare_subscriber(world_key(fleet, "done"),
                                          zenoh.handlers.Callback(on_done, indirect=False))]
    return bridge.session.liveliness().declare_token(world_key(fleet, "alive"))


async def world_state(bridge: Bridge, fleet: str, timeout: float = 2.0) -> WorldState | None:
    """The world's ground truth, or None when no world answers, two answer (one world, one
    responder) or its answer does not parse (each said in one line)."""
    replies = await bridge.get(world_key(fleet, "state"), timeout=timeout)
    if len(replies) > 1:
        log.warning("ALARM: %d responders answered for the world of fleet %s (one world, one "
                    "responder): its state is not used", len(replies), fleet)
        return None
    if not replies:
        return None
    try:
        return WorldState.model_validate_json(replies[0][1])
    except ValueError as err:  # pydantic's ValidationError is a ValueError
        log.warning("malformed world state from fleet %s (%s): not used", fleet,
                    str(err).splitlines()[0])
        return None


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
    from onsite.execution.stop import stop_on_signals

    stop = stop or stop_on_signals()  # from the start: a signal while it starts ends it cleanly
    session = open_session(endpoints)
    bridge = Bridge(session, asyncio.get_running_loop())
    try:
        if await bridge.get(world_key(fleet, "alive"), liveliness=True, timeout=1.0):
            raise UsageError(f"a world process is already live on fleet {fleet}; stop it first")
        world = World(scenario, seed=seed, faults=faults)
        token = serve_world(bridge, fleet, world)
        await stop.wait()
        token.undeclare()
        for item in world.declared:
            item.undeclare()
    finally:
        bridge.close()
        close_session(session)
