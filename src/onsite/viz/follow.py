"""Following a run as it happens: the live view of a real-time (fleet) run.

``LiveRun`` is the executor's observer. Each finished step or reallocation extends the run so
far; the run so far goes through the same message builder as a recording (``timed_messages``)
and what is settled and not yet sent goes to the live server. A robot's messages are settled up
to the end of its last finished step: how a call went is known when it ends. Meanwhile a step
that started moves its robot (``move``, called a few times a second): a navigating robot goes
along its path toward the target over the call's expected duration (``onsite.viz.underway``),
and snaps to where the call left it when it ends. On ``/tf`` a robot's poses go out in time
order: a settled pose no later than a pose already shown is not sent again.
"""

from __future__ import annotations

import logging
import math
import threading
import time
from collections.abc import Callable, Mapping

from onsite.core.documents import JsonObject
from onsite.execution.executor import RunObserver
from onsite.execution.trace import Reallocation, RobotTrace, Step, StepStart
from onsite.knowledge import KnowledgeSet
from onsite.occupancy import OccupancyMap
from onsite.pipeline import RunResult
from onsite.planning.types import Allocation, Decomposition, DecompositionStatus
from onsite.site import Site
from onsite.viz.channels import (
    ChannelMessage,
    knowledge_messages,
    pose_at,
    scene_messages,
    summary,
    timed_messages,
)
from onsite.viz.record import Channels
from onsite.viz.replay import Replay, build_replay, default_object
from onsite.viz.sdk import messages as fg
from onsite.viz.site_map import map_layer
from onsite.viz.underway import Pace, Underway, underway

log = logging.getLogger(__name__)

Stream = tuple[str, str | None]  # topic and robot: messages of one stream are sent in time order
SNAP = 1e-3
"""Seconds after the last pose shown ahead that a call's true end pose is shown, if not later."""
MOVE_EVERY = 0.25
"""Seconds between the poses of a navigating robot on its way (``LiveRun.move``)."""


class LiveRun(RunObserver):
    """Publishes a run on live channels while it runs; call it with each step or reallocation,
    tell it each step's start (``step_started``) and call ``move`` a few times a second."""

    def __init__(self, channels: Channels, site: Site, knowledge: KnowledgeSet, *,
                 obj: str | None = None, knowledge_name: str = "reported by the robots",
                 seed: int = 0, clock: Callable[[], float] = time.time,
                 grid: OccupancyMap | None = None):
        self.channels, self.site, self.knowledge = channels, site, knowledge
        self.grid = map_layer(grid) if grid is not None else None  # made once, drawn as it is
        self.obj, self.knowledge_name, self.seed, self.clock = obj, knowledge_name, seed, clock
        self.origin = clock()
        self.instruction, self.planner = "", ""
        self.decomposition: Decomposition | None = None
        self.allocation: Allocation = {}
        self.traces = {r: RobotTrace() for r in site.robots}
        self.reallocations: list[Reallocation] = []
        self.final: RunResult | None = None
        self.sent: dict[Stream, int] = {}
        self.underway: dict[str, Underway] = {}
        self.paces = {r: Pace() for r in site.robots}  # each robot's: its own time scale
        self.shown: dict[str, float] = {}  # per robot, the time of the last pose sent
        self.ahead: dict[str, float] = {}  # per robot, the time of the last pose sent ahead
        self.lock = threading.RLock()
        self.replay = build_replay(self.so_far(), site, knowledge, obj, self.grid)
        self._declare()
        self._log([m for m in scene_messages(self.replay, self.origin)
                   if obj is not None or not m.topic.startswith("/knowledge/")])

    def planned(self, instruction: str, planner: str, decomposition: Decomposition,
                allocation: Allocation) -> None:
        """The plan is made (execution starts now): send it, the heat layers and the start poses."""
        with self.lock:
            self.instruction, self.planner = instruction, planner
            self.decomposition, self.allocation = decomposition, dict(allocation)
            self.origin = self.clock()
            self._update("running", scene=False)
            self._log(knowledge_messages(self.replay, self.origin))

    def __call__(self, robot: str, event: Step | Reallocation) -> None:
        """The executor's observer: a robot finished a step, or a subtask moved."""
        with self.lock:
            ahead = self.ahead.get(robot, -math.inf)
            if isinstance(event, Step) and robot in self.traces:
                went = self.underway.pop(robot, None)
                if went is not None:
                    self.paces[robot].add(event, went.nominal)
                self.traces[robot].steps.append(event)
            elif isinstance(event, Reallocation):
                self.reallocations.append(event)
            self._update()
            if isinstance(event, Step) and ahead >= self.origin + event.end - 1e-9:
                self._snap(robot, event.end)

    def step_started(self, robot: str, start: StepStart) -> None:
        """A robot began a call: from now on ``move`` draws it on its way."""
        with self.lock:
            if robot in self.traces and self.final is None:
                self.underway[robot] = underway(self.replay.plan, self.site, robot,
                                                self.traces[robot], start, self.paces[robot])

    def run_started(self, started_at: float) -> None:
        """The executor's clock started (after the plan): the run's times count from it."""
        with self.lock:
            self.origin = max(self.origin, started_at)

    def time_scales(self, scales: Mapping[str, float]) -> None:
        """Each robot's wall seconds per simulated second: its pace before any call has ended."""
        with self.lock:
            for robot, scale in scales.items():
                if robot in self.paces and math.isfinite(scale) and scale > 0:
                    self.paces[robot].prior = scale

    def move(self) -> None:
        """Send where each navigating robot is now, along its expected path (what is known of a
        call before it ends)."""
        with self.lock:
            now = self.clock()
            for robot, going in self.underway.items():
                if going.frames is not None and now > self.shown.get(robot, -math.inf):
                    t = max(now - self.origin, going.start.start)
                    self._ahead(pose_at(robot, going.frames, t, now))

    def finish(self, result: RunResult) -> None:
        """The run ended: send what only the result says (halts, the last poses) and its summary."""
        with self.lock:
            self.final = result
            self.underway.clear()
            self._update("finished", scene=True)

    def refresh(self) -> None:
        """Send the scene and where each robot is now again, for clients that joined late."""
        with self.lock:
            now = self.clock()
            shown = self.obj is not None or self.decomposition is not None or self.final is not None
            self._log([m for m in scene_messages(self.replay, now)
                       if shown or not m.topic.startswith("/knowledge/")])
            for r, frames in self.replay.tracks.items():
                going = self.underway.get(r)
                if now > self.shown.get(r, -math.inf):  # the settled track: where it stands
                    ahead = going.frames if going is not None and going.frames is not None else frames
                    self._ahead(pose_at(r, ahead, max(now - self.origin, 0.0), now))

    def so_far(self) -> RunResult:
        """The run as far as it is known (the result itself once it has ended)."""
        if self.final is not None:
            return self.final
        d = self.decomposition
        subtasks = d.subtasks if d is not None else []
        moved = {m.subtask: m.to for m in self.reallocations}
        allocation = {sid: a.model_copy(update={"robot": moved[sid]}) if sid in moved else a
                      for sid, a in self.allocation.items()}
        return RunResult(
            instruction=self.instruction, scenario=self.site.name, planner=self.planner,
            knowledge=self.knowledge_name, seed=self.seed,
            status=d.status if d is not None else DecompositionStatus.OK,
            subtasks=subtasks, allocation=allocation, initial_allocation=dict(self.allocation),
            robots=self.traces, results=[], reallocations=list(self.reallocations), delivered=[],
            undelivered=[st.object for st in subtasks], halted=[], success=False,
            makespan=max((t.end for t in self.traces.values()), default=0.0), clock="wall", llm={})

    def _update(self, state: str | None = None, scene: bool = False) -> None:
        run = self.so_far()
        self.obj = self.obj or default_object(run)
        self.replay = build_replay(run, self.site, self.knowledge, self.obj, self.grid)
        if state is not None:
            self._log([ChannelMessage("/run", self.clock(), {**summary(self.replay), "state": state})])
        self._log(self._fresh(self.replay))
        if scene:
            self._log(scene_messages(self.replay, self.clock()))

    def _ahead(self, pose: ChannelMessage) -> None:
        """Send a pose ahead of what is settled (the robot's settled poses up to its time are
        then not sent)."""
        assert pose.robot is not None
        self.ahead[pose.robot] = pose.time
        self._log([pose])

    def _snap(self, robot: str, end: float) -> None:
        """A call ended no later than a pose already shown ahead: show its true end pose just
        after that one (a robot's poses go out in time order)."""
        at = self.shown[robot] + SNAP
        self._ahead(pose_at(robot, self.replay.tracks[robot], end, at))

    def _settled(self, robot: str) -> float:
        """Until when a robot's messages are final (all of them once the run has ended)."""
        if self.final is not None:
            return float("inf")
        return self.origin + self.traces[robot].end

    def _fresh(self, replay: Replay) -> list[ChannelMessage]:
        """The settled messages of each stream that were not sent yet."""
        streams: dict[Stream, list[ChannelMessage]] = {}
        for m in timed_messages(replay, self.origin):
            streams.setdefault((m.topic, m.robot), []).append(m)
        out: list[ChannelMessage] = []
        for key, messages in streams.items():
            ready = [m for m in messages if m.robot is None or m.time <= self._settled(m.robot) + 1e-6]
            out += [m for m in ready[self.sent.get(key, 0):] if not self._behind(m)]
            self.sent[key] = max(len(ready), self.sent.get(key, 0))
        return sorted(out, key=lambda m: m.time)

    def _behind(self, m: ChannelMessage) -> bool:
        """A settled pose no later than one shown ahead (sending it would go back in time)."""
        return m.topic == "/tf" and m.robot is not None and m.time <= self.ahead.get(m.robot, -math.inf)

    def _declare(self) -> None:
        """Advertise every channel of a run at once, so that a client can subscribe to all."""
        kinds: JsonObject = {"/run": {}, "/floor_plan": fg.SceneUpdate(),
                                 "/robots": fg.SceneUpdate(), "/tf": fg.FrameTransform(),
                                 "/carrying": fg.SceneUpdate(), "/log": fg.Log(), "/allocation": {}}
        kinds |= {f"/knowledge/{r}": fg.SceneUpdate() for r in self.site.robots}
        if self.grid is not None:
            kinds["/map"] = fg.Grid()
        for topic, proto in kinds.items():
            self.channels.declare(ChannelMessage(topic, self.origin, proto))

    def _log(self, messages: list[ChannelMessage]) -> None:
        for m in messages:
            self.channels.log(m)
            if m.topic == "/tf" and m.robot is not None:
                self.shown[m.robot] = max(m.time, self.shown.get(m.robot, -math.inf))
