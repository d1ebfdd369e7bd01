"""A planner that wraps another: every call goes to the wrapped planner unless a subclass
overrides it (to watch stages, record plans, time calls)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from onsite.context import PlanningContext
    from onsite.planning.events import PlannerEvent
    from onsite.planning.planners.base import Execution, PlannerProtocol
    from onsite.planning.types import Allocation, Decomposition, Subtask


class PlannerWrapper:
    """Delegates the planner protocol (and any other attribute) to ``inner``."""

    def __init__(self, inner: PlannerProtocol):
        self.inner = inner

    def __getattr__(self, name: str) -> Any:
        return getattr(self.inner, name)

    @property
    def name(self) -> str:
        return self.inner.name

    @property
    def events(self) -> list[PlannerEvent]:
        return self.inner.events

    def decompose(self, instruction: str, ctx: PlanningContext) -> Decomposition:
        return self.inner.decompose(instruction, ctx)

    def allocate(self, subtasks: list[Subtask], ctx: PlanningContext) -> Allocation:
        return self.inner.allocate(subtasks, ctx)

    def adapts(self, adapt: bool | None) -> bool:
        return self.inner.adapts(adapt)

    def execution(self, ctx: PlanningContext, decomposition: Decomposition, allocation: Allocation,
                  adapt: bool) -> Execution:
        return self.inner.execution(ctx, decomposition, allocation, adapt)

    def llm_usage(self) -> dict[str, int]:
        return self.inner.llm_usage()
