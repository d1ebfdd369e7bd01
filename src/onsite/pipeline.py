"""One instruction end to end: decompose, allocate, sequence and execute, then report."""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel, Field

from onsite.execution.executor import Executor
from onsite.execution.trace import RobotTrace, Trace
from onsite.knowledge import KnowledgeSet
from onsite.planning.planners import Planner
from onsite.planning.sequence import Sequencer, SubtaskResult, SubtaskStatus
from onsite.planning.types import (
    Allocation,
    Assignment,
    Decomposition,
    DecompositionStatus,
    Subtask,
)
from onsite.planning.view import PlanningContext, planning_view
from onsite.scenario import Scenario
from onsite.sim.faults import Fault
from onsite.sim.household import SimulatedHousehold


class RunResult(BaseModel):
    """Everything one run produced (``onsite run --json`` prints this)."""

    instruction: str
    scenario: str
    planner: str
    knowledge: str
    seed: int
    status: DecompositionStatus
    notes: list[str] = Field(default_factory=list)
    subtasks: list[Subtask]
    allocation: dict[str, Assignment]
    initial_allocation: dict[str, Assignment] = Field(default_factory=dict)
    robots: dict[str, RobotTrace]
    results: list[SubtaskResult]
    reallocations: list[dict[str, str]] = Field(default_factory=list)
    delivered: list[str]
    undelivered: list[str]
    halted: list[str]
    success: bool
    makespan: float
    llm: dict[str, int]
    events: list[dict[str, Any]] = Field(default_factory=list)


def plan(instruction: str, ctx: PlanningContext, planner: Planner) -> tuple[Decomposition, Allocation]:
    """Decompose and allocate (no execution): what the benchmarks score."""
    decomposition = planner.decompose(instruction, ctx)
    return decomposition, planner.allocate(decomposition.subtasks, ctx)


def make_sequencers(ctx: PlanningContext, planner: Planner, decomposition: Decomposition,
                    allocation: Allocation) -> dict[str, Sequencer]:
    """One sequencer per robot, loaded with its subtasks in decomposition order."""
    sequencers = {r: planner.sequencer(v, ctx) for r, v in ctx.robots.items()}
    for st in decomposition.subtasks:
        if st.id in allocation:
            sequencers[allocation[st.id].robot].add(st)
    return sequencers


def run_instruction(instruction: str, scenario: Scenario, knowledge: KnowledgeSet,
                    planner: Planner, *, knowledge_name: str = "", seed: int = 0,
                    faults: list[Fault] | None = None) -> RunResult:
    """Plan ``instruction`` and execute it on the simulated household."""
    ctx = planning_view(scenario, knowledge)
    decomposition, allocation = plan(instruction, ctx, planner)
    sequencers = make_sequencers(ctx, planner, decomposition, allocation)
    initial = dict(allocation)
    world = SimulatedHousehold(scenario, seed=seed, faults=faults)
    executor = Executor(world.backends(), {r: v.skills for r, v in ctx.robots.items()})

    def reallocate(halted: str, left: list[Subtask]) -> dict[str, list[Subtask]]:
        nonlocal ctx
        ctx = ctx.without(halted)
        new = planner.allocate(left, ctx)
        allocation.update(new)
        out: dict[str, list[Subtask]] = {}
        for st in left:
            if st.id in new:
                out.setdefault(new[st.id].robot, []).append(st)
        return out

    trace = executor.run(sequencers, reallocate)
    result = _report(instruction, scenario, planner, knowledge_name, seed, decomposition,
                     allocation, trace, sequencers, world)
    return result.model_copy(update={"initial_allocation": initial})


def _report(instruction: str, scenario: Scenario, planner: Planner, knowledge_name: str, seed: int,
            decomposition: Decomposition, allocation: Allocation, trace: Trace,
            sequencers: dict[str, Sequencer], world: SimulatedHousehold) -> RunResult:
    results = _final_results(sequencers)
    wanted = [st.object for st in decomposition.subtasks]
    delivered = [o for o in wanted if o in world.delivered]
    notes = list(decomposition.notes)
    notes += [f"{st.id} ({st.object}) was not allocated: no robot can act"
              for st in decomposition.subtasks if st.id not in allocation]
    return RunResult(
        instruction=instruction, scenario=scenario.name, planner=planner.name,
        knowledge=knowledge_name, seed=seed, status=decomposition.status, notes=notes,
        subtasks=decomposition.subtasks, allocation=allocation, robots=trace.robots,
        results=results, reallocations=trace.reallocations, delivered=delivered,
        undelivered=[o for o in wanted if o not in delivered],
        halted=[r for r, t in trace.robots.items() if t.halted],
        success=bool(wanted) and len(delivered) == len(wanted),
        makespan=trace.makespan, llm=planner.llm_usage(), events=list(planner.events),
    )


def _final_results(sequencers: dict[str, Sequencer]) -> list[SubtaskResult]:
    """Each subtask's last result (a reallocated subtask ends on the robot that took it over)."""
    last: dict[str, SubtaskResult] = {}
    for seq in sequencers.values():
        for res in seq.results():
            if res.subtask not in last or last[res.subtask].status is SubtaskStatus.PENDING:
                last[res.subtask] = res
    return sorted(last.values(), key=lambda r: int(r.subtask[1:]) if r.subtask[1:].isdigit() else 0)
