"""What a planner is: the protocol a run needs, and the base class every planner builds on.

A run asks a planner to decompose the instruction and allocate the subtasks, then for its
``execution``: each robot's sequencer, loaded with its subtasks, and the run's adapter (the
re-planning that happens while the robots work). The base class decomposes by the lexicon,
sequences grounded and, when a run adapts, gives robots that can retrieve a Bayesian search,
robots that can only search a scout's sequencer, and the run an ``Adaptation``. A new planner
overrides ``allocate`` and, as it needs, ``decompose``, ``sequencer`` or ``adaptive_sequencer``.
"""

from __future__ import annotations

from abc import ABC, abstractmethod
from dataclasses import dataclass
from typing import ClassVar, Protocol

from onsite.context import PlanningContext, RobotView
from onsite.core.skills import Skill
from onsite.core.tasks import Sequencer, Subtask
from onsite.errors import UsageError
from onsite.language import Usage
from onsite.planning.adapt.adaptation import Adaptation
from onsite.planning.adapt.scout import ScoutSequencer
from onsite.planning.decompose.lexicon import Lexicon, decompose_by_lexicon
from onsite.planning.decompose.words import unresolved_things
from onsite.planning.events import PlannerEvent
from onsite.planning.sequence.belief_sequencer import BeliefSequencer
from onsite.planning.sequence.grounded import GroundedSequencer
from onsite.planning.types import Allocation, Decomposition

_SEARCH = frozenset({Skill.NAVIGATION, Skill.OBJECT_DETECTION})


@dataclass
class Execution:
    """What carries out a plan: one sequencer per robot, loaded with its subtasks, and the run's
    adapter (None: the plan is kept as made)."""

    sequencers: dict[str, Sequencer]
    adapter: Adaptation | None = None


class PlannerProtocol(Protocol):
    """What a run needs of a planner (``Planner`` implements it; a wrapper delegates it)."""

    @property
    def name(self) -> str: ...
    @property
    def events(self) -> list[PlannerEvent]: ...

    def decompose(self, instruction: str, ctx: PlanningContext) -> Decomposition: ...
    def allocate(self, subtasks: list[Subtask], ctx: PlanningContext) -> Allocation: ...
    def adapts(self, adapt: bool | None) -> bool: ...
    def execution(self, ctx: PlanningContext, decomposition: Decomposition, allocation: Allocation,
                  adapt: bool) -> Execution: ...
    def llm_usage(self) -> dict[str, int]: ...


class Planner(ABC):
    """The base of every planner: lexicon decomposition, grounded sequencing, adaptation on demand.

    ``adaptive`` is whether a run adapts when not told; ``fixed_plans``, when set, says why this
    planner's plans cannot adapt (a run asked to adapt is then refused with that reason).
    """

    name: str = "planner"
    adaptive: bool = False
    fixed_plans: ClassVar[str] = ""
    seed: int
    events: list[PlannerEvent]

    def __init__(self, *, seed: int = 0) -> None:
        self.seed = seed
        self.__post_init__()

    def __post_init__(self) -> None:
        """Give a planner the base's state (a dataclass planner's ``__init__`` skips the base's)."""
        self.__dict__.setdefault("seed", 0)
        self.__dict__.setdefault("events", [])

    def decompose(self, instruction: str, ctx: PlanningContext) -> Decomposition:
        """One retrieval subtask per known object the instruction names; a thing it names that
        no robot knows is listed as unresolved, with a note, and the rest goes ahead."""
        found = decompose_by_lexicon(instruction, Lexicon(ctx.labels))
        missing = unresolved_things(instruction, ctx) if found.subtasks else []
        if missing:
            names = ", ".join(f"'{m}'" for m in missing)
            found.unresolved = missing
            found.notes.append(f"no robot knows {names}: left out; the known objects are "
                               f"{', '.join(sorted(ctx.labels))}")
        return found

    @abstractmethod
    def allocate(self, subtasks: list[Subtask], ctx: PlanningContext) -> Allocation:
        """Each subtask's robot (among ``ctx.active()``), with the reason."""

    def sequencer(self, view: RobotView, ctx: PlanningContext) -> Sequencer:
        """A robot's sequencer when the plan is kept as made."""
        return GroundedSequencer(view)

    def adaptive_sequencer(self, view: RobotView, ctx: PlanningContext) -> Sequencer:
        """A robot's sequencer when the run adapts: Bayesian search with hand-over for a robot
        that can retrieve, a scout's for one that can only search, else the fixed one."""
        if view.can_retrieve:
            return BeliefSequencer(view)
        if view.skills >= _SEARCH:
            return ScoutSequencer(view)
        return self.sequencer(view, ctx)

    def adapter(self, ctx: PlanningContext) -> Adaptation:
        """The run's re-planning (hand-over, idle robots taking queued work, scouts' sightings)."""
        return Adaptation(ctx)

    def adapts(self, adapt: bool | None) -> bool:
        """Whether a run re-plans as it goes: as asked, else as the planner prefers; a planner
        whose plans cannot adapt refuses to."""
        if adapt is None:
            return self.adaptive
        if adapt and self.fixed_plans:
            raise UsageError(f"planner {self.name!r} cannot adapt its plans while they run: "
                             f"{self.fixed_plans}", param="adapt")
        return adapt

    def execution(self, ctx: PlanningContext, decomposition: Decomposition, allocation: Allocation,
                  adapt: bool) -> Execution:
        """Every robot's sequencer, loaded with its subtasks in decomposition order, and the
        adapter when the run adapts."""
        make = self.adaptive_sequencer if adapt else self.sequencer
        sequencers = {r: make(v, ctx) for r, v in ctx.robots.items()}
        load(sequencers, decomposition.subtasks, allocation)
        return Execution(sequencers, self.adapter(ctx) if adapt else None)

    def llm_usage(self) -> dict[str, int]:
        """What the language model cost (none by default)."""
        return Usage().counts()


def load(sequencers: dict[str, Sequencer], subtasks: list[Subtask], allocation: Allocation) -> None:
    """Each allocated subtask to its robot's sequencer; every subtask to each scout (a scout
    looks for everything that is wanted)."""
    for st in subtasks:
        if st.id in allocation:
            sequencers[allocation[st.id].robot].add(st)
        for seq in sequencers.values():
            if isinstance(seq, ScoutSequencer):
                seq.add(st)
