"""One instruction end to end: decompose, allocate, sequence and execute, then report.

``run_instruction`` runs on any robot backends (simulated, remote, a user's); success is read
from the subtasks' results, never from a simulator. ``run_simulated`` is the in-process
simulated household, the default of ``onsite run``.
"""

from __future__ import annotations

import asyncio
from collections.abc import Callable, Mapping
from dataclasses import dataclass

from pydantic import BaseModel, Field

from onsite.context import PlanningContext, planning_view
from onsite.core.tasks import Sequencer, Subtask, SubtaskResult, SubtaskStatus
from onsite.execution.backend import AnyBackend
from onsite.execution.clock import Clock, SimulatedClock
from onsite.execution.executor import DEFAULT_DEADLINE, Deadline, Executor, Observer
from onsite.execution.trace import ClockKind, Reallocation, RobotTrace, Trace
from onsite.knowledge import KnowledgeSet
from onsite.planning import (
    Allocation,
    Assignment,
    Decomposition,
    DecompositionStatus,
    PlannerEvent,
    PlannerProtocol,
    annotate,
)
from onsite.scenario import Scenario
from onsite.sim.faults import Fault
from onsite.sim.household import SimulatedHousehold
from onsite.site import Site


@dataclass(frozen=True)
class Plan:
    """A plan as made: the instruction, its decomposition and the allocation; after a robot
    halted, the reallocated plan (``halted`` names that robot)."""

    instruction: str
    planner: str
    decomposition: Decomposition
    allocation: Allocation
    halted: str = ""


PlanHook = Callable[[Plan], None]
"""Told of the plan before the robots start, and of each reallocation."""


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
    reallocations: list[Reallocation] = Field(default_factory=list)
    delivered: list[str]
    undelivered: list[str]
    halted: list[str]
    success: bool
    makespan: float
    clock: ClockKind = "simulated"
    started_at: float | None = Field(default=None, ge=0.0, le=3e9, exclude_if=lambda v: v is None)
    """When a wall-clock run began (epoch seconds, before 2065: a recording's timestamps hold it
    plus a view's span); absent for simulated time and older runs."""
    llm: dict[str, int]
    events: list[PlannerEvent] = Field(default_factory=list)


def allocate(planner: PlannerProtocol, subtasks: list[Subtask], ctx: PlanningContext) -> Allocation:
    """The planner's allocation, kept to robots that can act, with each subtask's expected cost
    and success probability; none when no robot can act."""
    if not subtasks or not ctx.active():
        return {}
    alloc = planner.allocate(subtasks, ctx)
    kept = {sid: a for sid, a in alloc.items() if a.robot in ctx.active()}
    return annotate(kept, subtasks, ctx)


def plan(instruction: str, ctx: PlanningContext,
         planner: PlannerProtocol) -> tuple[Decomposition, Allocation]:
    """Decompose and allocate (no execution): what the benchmarks score."""
    decomposition = planner.decompose(instruction, ctx)
    return decomposition, allocate(planner, decomposition.subtasks, ctx)


async def arun_instruction(instruction: str, site: Site, knowledge: KnowledgeSet,
                           planner: PlannerProtocol, backends: Mapping[str, AnyBackend], *,
                           clock: Clock | None = None, deadline: Deadline = DEFAULT_DEADLINE,
                           knowledge_name: str = "", seed: int = 0, adapt: bool | None = None,
                           observer: Observer | None = None,
                           on_plan: PlanHook | None = None) -> RunResult:
    """Plan ``instruction`` and execute it on ``backends`` (one per robot of the site).

    ``adapt`` re-plans during execution (hand-over, idle robots taking queued work, Bayesian
    search, scouts' sightings); None leaves it to the planner (on for ``optimal``); a planner
    whose plans cannot adapt refuses it (``UsageError``, before anything is planned).
    ``observer`` is told of each finished step and each reallocation as it happens;
    ``on_plan`` of the plan before the robots start and of each reallocated plan.
    """
    adaptive = planner.adapts(adapt)
    ctx = planning_view(site, knowledge)
    decomposition, allocation = plan(instruction, ctx, planner)
    initial = dict(allocation)
    _tell(on_plan, Plan(instruction, planner.name, decomposition, initial))
    execution = planner.execution(ctx, decomposition, allocation, adaptive)
    skills = {r: v.skills for r, v in ctx.robots.items()}
    executor = Executor(backends, skills, clock=clock or SimulatedClock(), deadline=deadline,
                        adapter=execution.adapter, observer=observer)

    def reallocate(halted: str, left: list[Subtask]) -> dict[str, list[Subtask]]:
        nonlocal ctx
        ctx = ctx.without(halted)
        new = allocate(planner, left, ctx)
        allocation.update(new)
        for st in left:
            if st.id not in new:
                allocation.pop(st.id, None)
        _tell(on_plan, Plan(instruction, planner.name, decomposition, dict(allocation), halted))
        out: dict[str, list[Subtask]] = {}
        for st in left:
            if st.id in new:
                out.setdefault(new[st.id].robot, []).append(st)
        return out

    trace = await executor.arun(execution.sequencers, reallocate)
    result = _report(instruction, site.name, planner, knowledge_name, seed, decomposition,
                     allocation, trace, execution.sequencers)
    return result.model_copy(update={"initial_allocation": initial})


def _tell(on_plan: PlanHook | None, made: Plan) -> None:
    if on_plan is not None:
        on_plan(made)


def run_instruction(instruction: str, site: Site, knowledge: KnowledgeSet,
                    planner: PlannerProtocol, backends: Mapping[str, AnyBackend], *,
                    clock: Clock | None = None, deadline: Deadline = DEFAULT_DEADLINE,
                    knowledge_name: str = "", seed: int = 0, adapt: bool | None = None,
                    observer: Observer | None = None,
                    on_plan: PlanHook | None = None) -> RunResult:
    """The same as ``arun_instruction``, from synchronous code."""
    return asyncio.run(arun_instruction(instruction, site, knowledge, planner, backends,
                                        clock=clock, deadline=deadline,
                                        knowledge_name=knowledge_name, seed=seed, adapt=adapt,
                                        observer=observer, on_plan=on_plan))


def run_simulated(instruction: str, scenario: Scenario, knowledge: KnowledgeSet,
                  planner: PlannerProtocol, *, knowledge_name: str = "", seed: int = 0,
                  faults: list[Fault] | None = None, adapt: bool | None = None,
                  on_plan: PlanHook | None = None) -> RunResult:
    """Plan ``instruction`` and execute it on the simulated household, in simulated time."""
    world = SimulatedHousehold(scenario, seed=seed, faults=faults)
    return run_instruction(instruction, scenario.reported_site(), knowledge, planner, world.backends(),
                           knowledge_name=knowledge_name, seed=seed, adapt=adapt,
                           on_plan=on_plan)


def _report(instruction: str, scenario: str, planner: PlannerProtocol, knowledge_name: str, seed: int,
            decomposition: Decomposition, allocation: Allocation, trace: Trace,
            sequencers: dict[str, Sequencer]) -> RunResult:
    results = final_results(decomposition.subtasks, sequencers, trace)
    done = {r.subtask for r in results if r.status is SubtaskStatus.DELIVERED}
    wanted = decomposition.subtasks
    notes = list(decomposition.notes)
    notes += [f"{r.subtask} ({r.object}): {r.reason}" for r in results if not r.robot]
    return RunResult(
        instruction=instruction, scenario=scenario, planner=planner.name,
        knowledge=knowledge_name, seed=seed, status=decomposition.status, notes=notes,
        subtasks=wanted, allocation=allocation, robots=trace.robots,
        results=results, reallocations=trace.reallocations,
        delivered=[st.object for st in wanted if st.id in done],
        undelivered=[st.object for st in wanted if st.id not in done],
        halted=[r for r, t in trace.robots.items() if t.halted],
        success=bool(wanted) and len(done) == len(wanted),
        makespan=trace.makespan, clock=trace.clock, started_at=trace.started_at,
        llm=planner.llm_usage(),
        events=list(planner.events),
    )


def final_results(subtasks: list[Subtask], sequencers: Mapping[str, Sequencer],
                  trace: Trace) -> list[SubtaskResult]:
    """Each subtask's last result (a reallocated one ends on the robot that took it over);
    a subtask no robot could take ends failed, saying so."""
    last: dict[str, SubtaskResult] = {}
    for seq in sequencers.values():
        for res in seq.results():
            if res.subtask not in last or last[res.subtask].status is SubtaskStatus.PENDING:
                last[res.subtask] = res
    for st in subtasks:
        if st.id not in last:
            last[st.id] = SubtaskResult(subtask=st.id, object=st.object, robot="",
                                        status=SubtaskStatus.FAILED,
                                        reason=_why_unassigned(st, trace))
    return [last[st.id] for st in subtasks]


def _why_unassigned(st: Subtask, trace: Trace) -> str:
    halted = [r for r, t in trace.robots.items() if t.halted]
    if any(m.subtask == st.id for m in trace.reallocations) or halted:
        return "not reallocated: no robot able to take it is left" + (
            f" (halted: {', '.join(halted)})" if halted else "")
    return "not allocated: no robot can act"
