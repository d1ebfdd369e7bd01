"""The scout's sequencer: a robot that can search but not pick looks for every wanted object.

It visits its places once each, most promising first (the summed belief of the objects still
wanted), detects each wanted object there, and reports a sighting; the capable robot with the
lowest expected cost then fetches it. Scouts own no subtask, so they report no results.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import ClassVar

from onsite.context import RobotView
from onsite.core.skills import Outcome, Skill, SkillCall
from onsite.core.tasks import Subtask, SubtaskResult
from onsite.planning.allocate.cost import CostModel, distance
from onsite.planning.sequence.belief import Belief
from onsite.planning.sequence.belief_sequencer import Board, Sighted


@dataclass
class ScoutSequencer:
    """Searches for the objects of the subtasks it is given and reports where they are."""

    blocking: ClassVar[bool] = True
    """Its next call weighs every unvisited place: asked off the loop in real time."""

    view: RobotView
    model: CostModel = field(default_factory=CostModel)
    board: Board = field(default_factory=Board)
    sighted: Sighted | None = None
    here: str = ""
    _wanted: list[Subtask] = field(default_factory=list)
    _beliefs: dict[str, Belief] = field(default_factory=dict)
    _visited: set[str] = field(default_factory=set)
    _looking: list[Subtask] = field(default_factory=list)
    _target: str = ""

    def __post_init__(self) -> None:
        self.here = self.here or self.view.start

    @property
    def robot(self) -> str:
        return self.view.id

    def add(self, subtask: Subtask) -> None:
        self._wanted.append(subtask)
        self._beliefs[subtask.id] = Belief.prior(self.view, subtask.object, self.model)

    def next_call(self) -> SkillCall | None:
        """Detect what is still wanted here, else go to the most promising unvisited place."""
        self._looking = [st for st in self._looking if st.object not in self.board.found]
        if self._looking:
            return SkillCall(skill=Skill.OBJECT_DETECTION, argument=self._looking[0].object)
        target = self._next_place()
        if target is None:
            return None
        self._target = target
        return self.view.navigation(target)

    def observe(self, call: SkillCall, outcome: Outcome) -> None:
        if call.skill is Skill.NAVIGATION:
            self._visited.add(call.argument)
            if outcome.ok:
                self.here = call.argument
                self._looking = [st for st in self._open() if self._beliefs[st.id].places.get(
                    self.here, 0.0) > 0.0]
            return
        st = self._looking.pop(0)
        if outcome.ok:
            self.board.found[st.object] = self.here
            if self.sighted is not None:
                self.sighted(self.robot, st, self.here)
        else:
            self._beliefs[st.id].missed(self.here, self.model.miss_rate)

    def unfinished(self) -> list[Subtask]:
        return []

    def drop_unfinished(self) -> list[Subtask]:
        self._wanted, self._looking = [], []
        return []

    def results(self) -> list[SubtaskResult]:
        return []

    def _open(self) -> list[Subtask]:
        return [st for st in self._wanted if st.object not in self.board.found]

    def _next_place(self) -> str | None:
        wanted = self._open()
        if not wanted:
            return None
        places = [p for p in dict.fromkeys([*self.view.places, *self.view.map.rooms])
                  if p not in self._visited]
        if not places:
            return None

        def promise(place: str) -> tuple[float, float]:
            mass = sum(self._beliefs[st.id].places.get(place, 0.0) for st in wanted)
            return -round(mass, 3), distance(self.view, self.here, place)

        return min(places, key=promise)
