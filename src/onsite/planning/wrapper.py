"""A planner that wraps another: every call goes to the wrapped planner unless a subclass
overrides it (to watch stages, record plans, time calls)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from onsite.planning.planners import Planner
    from onsite.planning.sequence import Sequencer
    from onsite.planning.types import Allocation, Decomposition, Subtask
    from onsite.planning.view import PlanningContext, RobotView


class PlannerWrapper:
    """Delegates the ``Planner`` protocol (and any other attribute) to ``inner``."""

    def __init__(self, inner: Planner):
        self.inner = inner

    def __getattr__(self, name: str) -> Any:
        return getattr(self.inner, name)

    @property
    def name(self) -> str:
        return self.inner.name

    @property
    def events(self) -> list[dict[str, Any]]:
        return self.inner.events

    def decompose(self, instruction: str, ctx: PlanningContext) -> Decomposition:
        return self.inner.decompose(instruction, ctx)

    def allocate(self, subtasks: list[Subtask], ctx: PlanningContext) -> Allocation:
        return self.inner.allocate(subtasks, ctx)

    def sequencer(self, view: RobotView, ctx: PlanningContext) -> Sequencer:
        return self.inner.sequencer(view, ctx)

    def llm_usage(self) -> dict[str, int]:
        return self.inner.llm_usage()
