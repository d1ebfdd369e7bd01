"""Joint allocation that minimises the expected makespan (tie-break: expected travel).

Each subtask goes to one robot able to retrieve whose success probability is at least
``min_success`` (or, when no robot reaches it, to the most likely one); a robot's expected
finish is the sum of its subtasks' expected costs from its gather room plus the trip there
from its start. Solved with OR-Tools CP-SAT within a time limit, warm-started from a greedy
longest-first assignment that is also the fallback when the solver finds nothing.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from onsite.context import PlanningContext, RobotView
from onsite.extras import require
from onsite.planning.allocate.cost import (
    CostModel,
    Estimate,
    distance,
    estimate,
    fleet_belief,
    in_zone,
    start_offset,
)
from onsite.planning.allocate.grounded import allocate_grounded
from onsite.planning.events import Events, MakespanOverride
from onsite.planning.types import Allocation, Assignment, Subtask

SCALE = 10  # CP-SAT works in integers: tenths of a second / of a metre
Table = dict[str, dict[str, Estimate]]  # subtask id -> robot -> estimate


@dataclass(frozen=True)
class Settings:
    """Solver limits and the success threshold; ``fused``: price each robot's search by the
    fleet's belief (every robot's knowledge) rather than by its own knowledge alone.

    ``time_limit`` is CP-SAT's deterministic time (its count of work, about a second each on
    a desktop core), so a plan does not depend on the machine's load; with one worker the
    search is the same in every run (several workers may return another of equal optima)."""

    min_success: float = 0.3
    time_limit: float = 0.5
    workers: int = 1
    model: CostModel = field(default_factory=CostModel)
    fused: bool = False


def estimates(subtasks: list[Subtask], ctx: PlanningContext, model: CostModel,
              fused: bool = False) -> Table:
    """Every active robot's estimate for every subtask (``fused``: from the fleet's belief)."""
    robots = ctx.active()
    return {st.id: {r: _estimate(v, st.object, model, ctx if fused else None)
                    for r, v in robots.items()} for st in subtasks}


def _estimate(view: RobotView, obj: str, model: CostModel, ctx: PlanningContext | None) -> Estimate:
    """The robot's estimate from its knowledge or, given ``ctx``, from the fleet's belief
    (searched most likely first, ties nearer)."""
    if ctx is None:
        return estimate(view, obj, model)
    prior, belief = in_zone(view, fleet_belief(obj, ctx, model))
    order = sorted(belief, key=lambda p: (-round(belief[p], 3), distance(view, view.gather, p), p))
    return estimate(view, obj, model, order=order, prior=prior, belief=belief)


def eligible(table: Table, min_success: float) -> dict[str, list[str]]:
    """Robots allowed per subtask: likely enough, else only the likeliest ones."""
    out: dict[str, list[str]] = {}
    for sid, row in table.items():
        ok = [r for r, e in row.items() if e.success >= min_success]
        if not ok and row:
            best = max(e.success for e in row.values())
            ok = [r for r, e in row.items() if e.success >= best - 1e-9]
        out[sid] = ok
    return out


def greedy(table: Table, allowed: dict[str, list[str]], offset: dict[str, float]) -> dict[str, str]:
    """Longest subtask first, each to the robot that would finish it soonest."""
    finish = {r: 0.0 for row in table.values() for r in row}
    out: dict[str, str] = {}
    order = sorted(table, key=lambda s: -min((table[s][r].cost for r in allowed[s]), default=0.0))
    for sid in order:
        if not allowed[sid]:
            continue
        best = min(allowed[sid], key=lambda r: (_after(finish, offset, r, table[sid][r].cost),
                                                table[sid][r].travel, r))
        finish[best] = _after(finish, offset, best, table[sid][best].cost)
        out[sid] = best
    return out


def _after(finish: dict[str, float], offset: dict[str, float], robot: str, cost: float) -> float:
    return finish[robot] + cost + (offset[robot] if finish[robot] == 0.0 else 0.0)


def solve(table: Table, allowed: dict[str, list[str]], offset: dict[str, float],
          settings: Settings) -> tuple[dict[str, str], str]:
    """CP-SAT's assignment and how it was found (optimal, feasible or greedy fallback)."""
    hint = greedy(table, allowed, offset)
    if not hint:
        return hint, "greedy"
    return _cp_sat(table, allowed, offset, settings, hint)


def _cp_sat(table: Table, allowed: dict[str, list[str]], offset: dict[str, float],
            settings: Settings, hint: dict[str, str]) -> tuple[dict[str, str], str]:
    cp_model = require("ortools.sat.python.cp_model", "optimal",
                       "the expected-makespan allocation (planners optimal and hybrid)")
    m = cp_model.CpModel()
    robots = sorted({r for rs in allowed.values() for r in rs})
    x = {(s, r): m.new_bool_var(f"x_{s}_{r}") for s, rs in allowed.items() for r in rs}
    used = {r: m.new_bool_var(f"used_{r}") for r in robots}
    horizon = sum(max(int(table[s][r].cost * SCALE) for r in rs) for s, rs in allowed.items() if rs)
    horizon += max((int(offset[r] * SCALE) for r in robots), default=0) + 1
    makespan = m.new_int_var(0, horizon, "makespan")
    for s, rs in allowed.items():
        if rs:
            m.add_exactly_one(x[s, r] for r in rs)
    for r in robots:
        mine = [(s, x[s, r]) for s in allowed if (s, r) in x]
        for _, var in mine:
            m.add_implication(var, used[r])
        load = sum(int(table[s][r].cost * SCALE) * v for s, v in mine)
        m.add(load + int(offset[r] * SCALE) * used[r] <= makespan)
    travel = sum(int(table[s][r].travel * SCALE) * v for (s, r), v in x.items())
    weight = 1 + sum(max(int(table[s][r].travel * SCALE) for r in rs) for s, rs in allowed.items()
                     if rs)
    m.minimize(makespan * weight + travel)
    for (s, r), v in x.items():
        m.add_hint(v, hint.get(s) == r)
    solver = cp_model.CpSolver()
    solver.parameters.max_deterministic_time = settings.time_limit
    solver.parameters.num_workers = settings.workers
    status = solver.solve(m)
    if status not in (cp_model.OPTIMAL, cp_model.FEASIBLE):
        return hint, "greedy"
    how = "optimal" if status == cp_model.OPTIMAL else "feasible"
    return {s: r for (s, r), v in x.items() if solver.boolean_value(v)}, how


def allocate_optimal(subtasks: list[Subtask], ctx: PlanningContext,
                     settings: Settings | None = None) -> Allocation:
    """The makespan-optimal allocation of ``subtasks`` to the robots of ``ctx``."""
    settings = settings or Settings()
    robots = ctx.active()
    if not robots or not subtasks:
        return {}
    table = estimates(subtasks, ctx, settings.model, settings.fused)
    allowed = eligible(table, settings.min_success)
    offset = {r: start_offset(v, settings.model) for r, v in robots.items()}
    chosen, how = solve(table, allowed, offset, settings)
    if how != "optimal":  # not proven: the default's allocation is kept when it is expected better
        chosen, how = better_of(chosen, how, allocate_grounded(subtasks, ctx), table, offset)
    out: Allocation = {}
    for st in subtasks:
        if st.id not in chosen:
            continue
        e = table[st.id][chosen[st.id]]
        out[st.id] = Assignment(
            robot=e.robot, unknown=not robots[e.robot].knowledge.knows(st.object),
            reason=f"{how if ' ' in how else f'expected makespan {how}'}: {e.cost:.0f} s at "
                   f"success {e.success:.2f}",
            scores={r: v.success for r, v in table[st.id].items()},
            expected_cost=e.cost, success_probability=e.success)
    return out


def better_of(chosen: dict[str, str], how: str, default: Allocation, table: Table,
               offset: dict[str, float]) -> tuple[dict[str, str], str]:
    """The solver's unproven assignment, or the default planner's when its expected makespan
    is lower (said in each reason)."""
    theirs = {sid: a.robot for sid, a in default.items() if sid in table and a.robot in table[sid]}
    if set(theirs) != set(chosen):
        return chosen, how
    mine, other = _makespan(chosen, table, offset), _makespan(theirs, table, offset)
    if other < mine - 1e-9:
        return theirs, (f"the default's allocation, kept: expected makespan {other:.0f} s, below "
                        f"the solver's best within its time limit ({how}, {mine:.0f} s)")
    return chosen, how


def _makespan(chosen: dict[str, str], table: Table, offset: dict[str, float]) -> float:
    load: dict[str, float] = {}
    for sid, robot in chosen.items():
        load[robot] = load.get(robot, offset[robot]) + table[sid][robot].cost
    return max(load.values(), default=0.0)


def annotate(alloc: Allocation, subtasks: list[Subtask], ctx: PlanningContext,
             model: CostModel | None = None) -> Allocation:
    """Fill in expected cost and success probability where an allocation lacks them."""
    model = model or CostModel()
    objects = {st.id: st.object for st in subtasks}
    out: Allocation = {}
    for sid, a in alloc.items():
        if a.expected_cost is None and sid in objects and a.robot in ctx.robots:
            e = estimate(ctx.robots[a.robot], objects[sid], model)
            a = a.model_copy(update={"expected_cost": e.cost, "success_probability": e.success})
        out[sid] = a
    return out


def expected_makespan(alloc: Allocation, table: Table, offset: dict[str, float]) -> float:
    """The largest robot's expected finish under ``alloc`` (estimates from ``table``)."""
    return _makespan({sid: a.robot for sid, a in alloc.items()
                      if sid in table and a.robot in table[sid]}, table, offset)


def check_costs(proposed: Allocation, subtasks: list[Subtask], ctx: PlanningContext,
                events: Events, settings: Settings | None = None,
                slack: float = 1.15) -> Allocation:
    """The cost check of a proposed allocation: kept unless its expected makespan exceeds the
    optimal one by more than ``slack`` (then the optimal allocation, with an event saying so)."""
    settings = settings or Settings()
    robots = ctx.active()
    if not proposed or not robots:
        return proposed
    best = allocate_optimal(subtasks, ctx, settings)
    table = estimates(subtasks, ctx, settings.model)
    offset = {r: start_offset(v, settings.model) for r, v in robots.items()}
    mine, optimum = expected_makespan(proposed, table, offset), expected_makespan(best, table, offset)
    if mine <= slack * optimum or set(best) != set(proposed):
        return proposed
    events.append(MakespanOverride(proposed=round(mine, 1), optimal=round(optimum, 1)))
    return {sid: a.model_copy(update={"reason": f"override: the proposal's expected makespan "
                                                f"{mine:.0f} s is over {slack:g}x the optimal "
                                                f"{optimum:.0f} s; {a.reason}"})
            for sid, a in best.items()}
