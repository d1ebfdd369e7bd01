"""The world's ledger of skill calls: begun (outcome known, effect held back), then applied once.

``begin`` runs the simulated skill to learn its outcome and effect, then puts the world back as
it was and keeps the effect pending, the objects it moves reserved (another robot's call that
would move one fails at its begin); ``complete`` applies it; ``abort`` drops it. A call id seen
before gets its recorded answer again and is never run twice.
"""

from __future__ import annotations

from collections import Counter, OrderedDict
from dataclasses import dataclass

from onsite.core.skills import Outcome, OutcomeKind
from onsite.fleet.wire.protocol import ActRequest
from onsite.sim.household import SimulatedHousehold, SimulatedRobot

KEEP = 10_000
"""Final answers remembered (call ids seen again within them are answered, not re-run)."""

BodyState = tuple[str, list[str], set[str]]


@dataclass
class Pending:
    """A begun call: its outcome, the objects it moves (before and after) and the body after it."""

    robot: str
    outcome: Outcome
    before: dict[str, str]
    after: dict[str, str]
    delivered: list[str]
    body: BodyState


def _body(robot: SimulatedRobot) -> BodyState:
    return robot.room, list(robot.held), set(robot.detected)


def _restore(robot: SimulatedRobot, state: BodyState) -> None:
    robot.room, robot.held, robot.detected = state[0], list(state[1]), set(state[2])


class Ledger:
    """Every call's phase at the world, by call id; counts the calls applied per robot."""

    def __init__(self, household: SimulatedHousehold) -> None:
        self.household = household
        self.pending: dict[str, Pending] = {}
        self.done: OrderedDict[str, Outcome] = OrderedDict()
        self.applied: Counter[str] = Counter()
        self.reserved: dict[str, str] = {}

    def refuse(self, reason: str, kind: OutcomeKind = OutcomeKind.REFUSED) -> Outcome:
        return Outcome.failure(reason, halted=True, kind=kind)

    def forget(self, robot: str) -> None:
        """Drop a robot's begun calls (its process restarted: they can never complete)."""
        for cid in [c for c, p in self.pending.items() if p.robot == robot]:
            self._release(cid)

    def act(self, body: SimulatedRobot, request: ActRequest) -> Outcome:
        """One phase of call ``request.id``; an id without a phase's state is answered, not run."""
        cid = request.id
        if cid in self.done:
            return self.done[cid]
        if request.phase == "begin":
            if cid in self.pending:
                return self.pending[cid].outcome
            return self._begin(body, request)
        pending = self._release(cid)
        if pending is None:
            return Outcome.failure(f"unknown call {cid}: never begun at this world (it was reset?)")
        outcome = (self._apply(body, pending) if request.phase == "complete"
                   else Outcome.failure("aborted: the call was cancelled before it completed",
                                        kind=OutcomeKind.CANCELLED))
        self._remember(cid, outcome)
        return outcome

    def _begin(self, body: SimulatedRobot, request: ActRequest) -> Outcome:
        h = self.household
        location, count, before = dict(h.location), len(h.delivered), _body(body)
        outcome = body.act(request.call)
        moved = {o: where for o, where in h.location.items() if location.get(o) != where}
        pending = Pending(robot=request.robot, outcome=outcome,
                          before={o: location[o] for o in moved if o in location}, after=moved,
                          delivered=h.delivered[count:], body=_body(body))
        h.location.update(pending.before)
        del h.delivered[count:]
        _restore(body, before)
        busy = [o for o in moved if o in self.reserved]
        if busy:
            holder = self.pending[self.reserved[busy[0]]].robot
            return Outcome.failure(f"{busy[0]} is being moved by {holder}", duration=0.0)
        if request.id:
            self.pending[request.id] = pending
            self.reserved.update({o: request.id for o in moved})
        else:  # an act without an id (an old client): applied at once, as before
            self._apply(body, pending)
        return outcome

    def body_after(self, cid: str) -> BodyState | None:
        """The body as a begun call leaves it (None: not pending)."""
        pending = self.pending.get(cid)
        return None if pending is None else pending.body

    def _release(self, cid: str) -> Pending | None:
        pending = self.pending.pop(cid, None)
        if pending is not None:
            for o in pending.after:
                self.reserved.pop(o, None)
        return pending

    def _apply(self, body: SimulatedRobot, pending: Pending) -> Outcome:
        h = self.household
        clash = [o for o, was in pending.before.items() if h.location.get(o) != was]
        if clash:
            return Outcome.failure(f"{', '.join(clash)} moved while the call ran", duration=0.0)
        h.location.update(pending.after)
        h.delivered.extend(pending.delivered)
        _restore(body, pending.body)
        self.applied[pending.robot] += 1
        return pending.outcome

    def _remember(self, cid: str, outcome: Outcome) -> None:
        self.done[cid] = outcome
        while len(self.done) > KEEP:
            self.done.popitem(last=False)
