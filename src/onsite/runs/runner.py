"""One run, whatever the robots: plan (or take the given plan), execute, settle, report.

``run(spec, robots, hooks)`` is the one path: simulated robots, your own backends and a fleet
differ only in the provider that opens them.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping

from onsite.context import PlanningContext, planning_view
from onsite.core.skills import Skill, Status
from onsite.core.tasks import Sequencer, Subtask, SubtaskResult, SubtaskStatus
from onsite.errors import OnsiteError
from onsite.execution.executor import Adapter, Executor, Observer
from onsite.execution.stop import Stop
from onsite.execution.trace import RobotTrace, Trace
from onsite.experience import append_observations
from onsite.planning import (
    Allocation,
    Assignment,
    Decomposition,
    DecompositionStatus,
    PlannerProtocol,
    annotate,
)
from onsite.planning.allocate.grounded import allocate_grounded
from onsite.runs.delivery import delivery_site
from onsite.runs.hooks import RunHooks
from onsite.runs.result import Fate, ObjectFate, Plan, RunResult, RunStatus
from onsite.runs.robots import RobotProvider, Robots, RobotSession
from onsite.runs.spec import RunSpec


async def run(spec: RunSpec, robots: RobotProvider, hooks: RunHooks | None = None) -> RunResult:
    """Plan ``spec.instruction`` for the provider's robots and execute it on them."""
    hooks = hooks or RunHooks()
    stop = hooks.stop or Stop()
    async with robots.open(spec, stop) as session:
        site = delivery_site(session.robots.site, spec.instruction, spec.deliver_to)
        session.robots = dataclasses.replace(session.robots, site=site)
        result = await _execute(spec, session, hooks, stop)
        result = await session.finish(result)
        site = session.robots.site
    if spec.record_observations is not None:
        append_observations(site, result.robots, spec.record_observations)
    return settled(result, stop)


async def _execute(spec: RunSpec, session: RobotSession, hooks: RunHooks, stop: Stop) -> RunResult:
    """Plan, then run every robot's skill loop until all are idle, halted or stopped."""
    bots = session.robots
    planner, observer = spec.planner, hooks.observer_for(bots)
    ctx = planning_view(bots.site, bots.knowledge)
    decomposition, allocation = _first_plan(spec, ctx, hooks)
    initial = dict(allocation)

    def tell(made: Plan) -> None:
        session.planned(made)
        hooks.tell_plan(made)

    tell(Plan(spec.instruction, planner.name, decomposition, initial))
    hooks.tell_stage(f"{planner.name}: executing (robots run their skills; {bots.clock.kind} time)")
    execution = planner.execution(ctx, decomposition, allocation, spec.adaptive)
    notes: list[str] = []

    def reallocate(halted: str, left: list[Subtask]) -> dict[str, list[Subtask]]:
        nonlocal ctx
        ctx = ctx.without(halted)
        hooks.tell_stage(f"{planner.name}: reallocating {len(left)} subtask(s) of {halted}")
        new = {} if stop.is_set() else hand_over(planner, left, ctx, notes)  # a stopping run: none
        allocation.update(new)
        for st in left:  # kept with the robot that had it, saying why nobody took it over
            if st.id not in new and st.id in allocation:
                allocation[st.id] = Assignment(robot=halted, reason=f"{halted} halted before "
                                               "finishing it; no robot able to take it over is left")
        tell(Plan(spec.instruction, planner.name, decomposition, dict(allocation), halted))
        out: dict[str, list[Subtask]] = {}
        for st in left:
            if st.id in new:
                out.setdefault(new[st.id].robot, []).append(st)
        return out

    trace = await _executor(bots, ctx, execution.adapter, observer, stop).arun(
        execution.sequencers, reallocate)
    result = report(spec, bots, decomposition, allocation, trace, execution.sequencers)
    return result.model_copy(update={"initial_allocation": initial,
                                     "notes": [*result.notes, *notes]})


def _executor(bots: Robots, ctx: PlanningContext, adapter: Adapter | None,
              observer: Observer | None, stop: Stop) -> Executor:
    skills = {r: v.skills for r, v in ctx.robots.items()}
    return Executor(bots.backends, skills, clock=bots.clock, deadline=bots.deadline,
                    adapter=adapter, observer=observer, stop=stop)


def _first_plan(spec: RunSpec, ctx: PlanningContext,
                hooks: RunHooks) -> tuple[Decomposition, Allocation]:
    """The given plan (kept to robots that can act), else the planner's."""
    planner = spec.planner
    if spec.given is not None:
        decomposition = spec.given.decomposition
        return decomposition, _kept(dict(spec.given.allocation), decomposition.subtasks, ctx)
    hooks.tell_stage(f"{planner.name}: decomposing the instruction")
    decomposition = planner.decompose(spec.instruction, ctx)
    hooks.tell_stage(f"{planner.name}: allocating {len(decomposition.subtasks)} subtask(s)")
    return decomposition, allocate(planner, decomposition.subtasks, ctx)


def allocate(planner: PlannerProtocol, subtasks: list[Subtask], ctx: PlanningContext) -> Allocation:
    """The planner's allocation, kept to robots that can act, with each subtask's expected cost
    and success probability; none when no robot can act."""
    if not subtasks or not ctx.active():
        return {}
    return _kept(planner.allocate(subtasks, ctx), subtasks, ctx)


def hand_over(planner: PlannerProtocol, subtasks: list[Subtask], ctx: PlanningContext,
              notes: list[str]) -> Allocation:
    """The planner's allocation of a halted robot's subtasks; when the planner cannot make one
    mid-run (its model missing, say), the robots' knowledge alone hands them over, with a note:
    a run never ends half-way on what was checkable before it began."""
    try:
        return allocate(planner, subtasks, ctx)
    except OnsiteError as err:
        notes.append(f"reallocation by the robots' knowledge alone: {planner.name} could not "
                     f"reallocate ({err})")
        return _kept(allocate_grounded(subtasks, ctx), subtasks, ctx) if ctx.active() else {}


def _kept(alloc: Allocation, subtasks: list[Subtask], ctx: PlanningContext) -> Allocation:
    kept = {sid: a for sid, a in alloc.items() if a.robot in ctx.active()}
    return annotate(kept, subtasks, ctx)


def plan(instruction: str, ctx: PlanningContext,
         planner: PlannerProtocol) -> tuple[Decomposition, Allocation]:
    """Decompose and allocate (no execution): what the benchmarks score."""
    decomposition = planner.decompose(instruction, ctx)
    return decomposition, allocate(planner, decomposition.subtasks, ctx)


def report(spec: RunSpec, bots: Robots, decomposition: Decomposition, allocation: Allocation,
           trace: Trace, sequencers: Mapping[str, Sequencer]) -> RunResult:
    """The run's result from its plan and trace (fates from the trace alone)."""
    results = final_results(decomposition.subtasks, sequencers, trace)
    wanted = decomposition.subtasks
    notes = list(decomposition.notes)
    notes += [f"{r.subtask} ({r.object}): {r.reason}" for r in results if not r.robot]
    planner = spec.planner
    result = RunResult(
        instruction=spec.instruction, scenario=bots.site.name, planner=planner.name,
        knowledge=bots.knowledge_name, seed=spec.seed, status=decomposition.status, notes=notes,
        subtasks=wanted, allocation=allocation, robots=trace.robots,
        results=results, reallocations=trace.reallocations, delivered=[], undelivered=[],
        halted=[r for r, t in trace.robots.items() if t.halted],
        success=False, makespan=trace.makespan, clock=trace.clock, started_at=trace.started_at,
        llm=planner.llm_usage(), events=list(planner.events))
    return with_fates(result, trace_fates(result))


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


def carried(trace: RobotTrace) -> str | None:
    """The object a robot held at the end of its trace (picked and not placed since)."""
    holding: str | None = None
    for step in trace.steps:
        if step.outcome is Status.SUCCEEDED and step.skill is Skill.PICK:
            holding = step.argument
        elif step.outcome is Status.SUCCEEDED and step.skill is Skill.PLACE:
            holding = None
    return holding


def trace_fates(result: RunResult) -> list[ObjectFate]:
    """Every object asked for, as the trace says it ended: delivered, held by the robot that
    picked it last and never put it down, or still in its room."""
    done = {r.object for r in result.results if r.status is SubtaskStatus.DELIVERED}
    holders = {obj: r for r, t in result.robots.items() if (obj := carried(t)) is not None}
    out = []
    for st in result.subtasks:
        if st.object in done:
            out.append(ObjectFate(object=st.object, fate=Fate.DELIVERED))
        elif st.object in holders:
            out.append(ObjectFate(object=st.object, fate=Fate.HELD, holder=holders[st.object],
                                  detail=f"{holders[st.object]} picked it and never put it down"))
        else:
            out.append(ObjectFate(object=st.object, fate=Fate.IN_ROOM, detail="never picked"))
    return out


def with_fates(result: RunResult, fates: list[ObjectFate]) -> RunResult:
    """The result with these fates, and what was delivered as they say."""
    delivered = {f.object for f in fates if f.fate is Fate.DELIVERED}
    wanted = [st.object for st in result.subtasks]
    return result.model_copy(update={
        "fates": fates, "delivered": [o for o in wanted if o in delivered],
        "undelivered": [o for o in wanted if o not in delivered],
        "success": bool(wanted) and all(o in delivered for o in wanted)})


def settled(result: RunResult, stop: Stop) -> RunResult:
    """The result with its run status (and, when stopped, the note saying by what)."""
    if stop.is_set():
        note = (f"interrupted by {stop.reason}: every call in flight was cancelled; this is the "
                "partial result")
        return result.model_copy(update={"run_status": RunStatus.INTERRUPTED,
                                         "notes": [*result.notes, note]})
    return result.model_copy(update={"run_status": status_of(result)})


def status_of(result: RunResult) -> RunStatus:
    """Succeeded, partly, failed, or refused (nothing the robots know was asked for)."""
    if result.status is DecompositionStatus.NO_KNOWN_OBJECTS or not result.subtasks:
        return RunStatus.REFUSED
    if result.success:
        return RunStatus.SUCCEEDED
    return RunStatus.PARTLY if result.delivered else RunStatus.FAILED
