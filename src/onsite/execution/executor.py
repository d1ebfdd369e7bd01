"""The closed-loop parallel executor: the only place that loops over time.

Every robot runs its own loop (ask its sequencer for the next skill call, execute it on its
backend, feed the outcome back) concurrently in simulated time: events are processed in time
order, so robots overlap and the makespan is the latest end. A halted robot's unfinished
subtasks are handed to a reallocation callback at run time.
"""

from __future__ import annotations

import heapq
import logging
from collections.abc import Callable, Mapping
from dataclasses import dataclass

from onsite.execution.backend import RobotBackend
from onsite.execution.skills import Outcome, Skill, SkillCall
from onsite.execution.trace import RobotTrace, Step, Trace
from onsite.planning.sequence import Sequencer
from onsite.planning.types import Subtask

log = logging.getLogger(__name__)

Reallocate = Callable[[str, list[Subtask]], dict[str, list[Subtask]]]


@dataclass
class Executor:
    """Runs sequencers against backends; ``skills`` limits what each robot may execute."""

    backends: Mapping[str, RobotBackend]
    skills: Mapping[str, frozenset[Skill]]
    max_steps: int = 200

    def run(self, sequencers: Mapping[str, Sequencer],
            reallocate: Reallocate | None = None) -> Trace:
        """Execute until every robot is idle or halted; returns the trace."""
        for backend in self.backends.values():
            backend.setup()
        traces = {r: RobotTrace() for r in sequencers}
        trace = Trace(robots=traces)
        clock = dict.fromkeys(sequencers, 0.0)
        ready = [(0.0, i, r) for i, r in enumerate(sequencers)]
        heapq.heapify(ready)
        idle: set[str] = set()
        order = {r: i for i, r in enumerate(sequencers)}
        while ready:
            now, _, robot = heapq.heappop(ready)
            call = sequencers[robot].next_call()
            if call is None or len(traces[robot].steps) >= self.max_steps:
                if call is not None:
                    self._halt(robot, traces, "step limit reached")
                idle.add(robot)
                continue
            outcome = self._execute(robot, call)
            end = now + outcome.duration
            traces[robot].steps.append(self._step(len(traces[robot].steps) + 1, call, outcome,
                                                  now, end))
            sequencers[robot].observe(call, outcome)
            clock[robot] = end
            if outcome.halted:
                self._halt(robot, traces, outcome.reason)
                for other in self._hand_over(robot, end, sequencers, reallocate, trace):
                    if other in idle:
                        idle.discard(other)
                        heapq.heappush(ready, (max(clock[other], end), order[other], other))
                continue
            heapq.heappush(ready, (end, order[robot], robot))
        return trace

    def _execute(self, robot: str, call: SkillCall) -> Outcome:
        """Validate the call against the robot's skills, then run it on the backend."""
        if call.skill not in self.skills[robot]:
            return Outcome.failure(f"{call.skill.value} is not a skill of {robot}")
        return self.backends[robot].execute(call)

    @staticmethod
    def _step(n: int, call: SkillCall, outcome: Outcome, start: float, end: float) -> Step:
        return Step(step=n, skill=call.skill.value, argument=call.argument,
                    outcome=outcome.status, reason=outcome.reason, start=round(start, 2),
                    end=round(end, 2))

    @staticmethod
    def _halt(robot: str, traces: dict[str, RobotTrace], reason: str | None) -> None:
        traces[robot].halted, traces[robot].halt_reason = True, reason
        log.info("%s halted: %s", robot, reason)

    @staticmethod
    def _hand_over(robot: str, when: float, sequencers: Mapping[str, Sequencer],
                   reallocate: Reallocate | None, trace: Trace) -> list[str]:
        """Give a halted robot's unfinished subtasks to others; returns who received any."""
        left = sequencers[robot].drop_unfinished()
        if not left or reallocate is None:
            return []
        plan = reallocate(robot, left)
        for other, subtasks in plan.items():
            for st in subtasks:
                sequencers[other].add(st)
                trace.reallocations.append({"subtask": st.id, "object": st.object,
                                            "from": robot, "to": other, "time": f"{when:.1f}"})
        return [r for r, s in plan.items() if s]
