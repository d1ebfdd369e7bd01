"""The ``optimal`` planner: makespan-optimal allocation and adaptive execution.

Decomposition is the grounded planner's (a language model, when given, only resolves ambiguous
instructions). Allocation starts from the CP-SAT assignment that minimises the expected makespan
from every robot's own knowledge (``onsite.planning.allocate.optimal``) and from the grounded
allocation (the default planner's check), then prices each candidate by imagined runs of this
planner's own execution (``onsite.planning.planners.rollout``): the sequencers and re-planning
that will run, in worlds drawn from the robots' knowledge. The lowest expected makespan is kept,
improved by moving single subtasks while that lowers it; the reason says which candidate won and
by how much. Robots search by belief and re-plan as they go.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import partial

from onsite.context import PlanningContext, RobotView
from onsite.planning.adapt.adaptation import Adaptation
from onsite.planning.adapt.scout import ScoutSequencer
from onsite.planning.allocate.cost import CostModel, fleet_belief
from onsite.planning.allocate.optimal import Settings, allocate_optimal, eligible, estimates
from onsite.planning.planners.base import load
from onsite.planning.planners.grounded import GroundedPlanner
from onsite.planning.planners.lookout import LookoutAdaptation, LookoutSequencer, SharingScout
from onsite.planning.planners.rollout import expected_run, sample_worlds
from onsite.planning.sequence.belief_sequencer import BeliefSequencer, search_tries
from onsite.planning.sequence.grounded import Sequencer
from onsite.planning.types import Allocation, Assignment, Subtask

SOLVER, DEFAULT, MOVED = "the solver's", "the default planner's (grounded)", "improved by moves"


@dataclass(frozen=True)
class Imagination:
    """How candidate allocations are priced: ``worlds`` imagined runs each (0: the solver's
    allocation as it is), and at most ``evaluations`` candidates priced per allocation."""

    worlds: int = 8
    evaluations: int = 16
    seed: int = 0


@dataclass
class OptimalPlanner(GroundedPlanner):
    """Expected-makespan allocation (CP-SAT, priced by imagined runs) and adaptive sequencers."""

    name: str = "optimal"
    adaptive: bool = True
    settings: Settings = field(default_factory=lambda: Settings(
        model=CostModel(tries=search_tries()), fused=True))
    imagination: Imagination = field(default_factory=Imagination)

    def allocate(self, subtasks: list[Subtask], ctx: PlanningContext) -> Allocation:
        solver = allocate_optimal(subtasks, ctx, self.settings)
        if self.imagination.worlds <= 0 or not solver:
            return solver
        return self.priced(subtasks, ctx, solver, GroundedPlanner.allocate(self, subtasks, ctx))

    def priced(self, subtasks: list[Subtask], ctx: PlanningContext, solver: Allocation,
               default: Allocation) -> Allocation:
        """The candidate with the lowest expected makespan in imagined runs, each subtask's reason
        saying which it is and what the others were expected to take."""
        pricing = _Pricing(self, subtasks, ctx)
        if _robots(default) == _robots(solver) and not pricing.choice(solver):
            return solver  # nothing else to compare it with
        scores = {SOLVER: pricing.score(solver)}
        if set(default) == set(solver) and _robots(default) != _robots(solver):
            scores[DEFAULT] = pricing.score(default)
        base = solver if scores[SOLVER] <= scores.get(DEFAULT, scores[SOLVER]) else default
        moved, score = pricing.improve(base, min(scores.values()))
        if score < min(scores.values()) - 1e-9:
            scores[MOVED] = score
        chosen = min(scores, key=lambda k: (scores[k], k != SOLVER))
        alloc = {SOLVER: solver, DEFAULT: default, MOVED: moved}[chosen]
        return _explained(alloc, solver, chosen, scores, self.imagination.worlds)

    def sequencer(self, view: RobotView, ctx: PlanningContext) -> Sequencer:
        """A searching sequencer whose looks miss as often as the robot says its detector
        fails (the nominal miss rate when it says nothing)."""
        model = self.settings.model.for_robot(view)
        fleet = partial(fleet_belief, ctx=ctx, model=self.settings.model) if self.settings.fused \
            else None
        if view.can_retrieve:
            return LookoutSequencer(view, model=model, fleet=fleet)
        return SharingScout(view, model=model, fleet=fleet)

    def adapter(self, ctx: PlanningContext) -> Adaptation:
        """The base's re-planning, with idle robots looking out for objects searched in vain."""
        return LookoutAdaptation(ctx)

    def adaptive_sequencer(self, view: RobotView, ctx: PlanningContext) -> Sequencer:
        """Its searching sequencers, adaptive already (the run's adaptation wires them); any
        other as the base makes it."""
        fixed = self.sequencer(view, ctx)
        if isinstance(fixed, BeliefSequencer | ScoutSequencer):
            return fixed
        return super().adaptive_sequencer(view, ctx)

    def imagined(self, subtasks: list[Subtask], ctx: PlanningContext,
                 allocation: Allocation) -> tuple[dict[str, Sequencer], Adaptation | None]:
        """The sequencers (loaded) and adapter a run of ``allocation`` would have (adapting as
        this planner's runs do unless told)."""
        make = self.adaptive_sequencer if self.adaptive else self.sequencer
        sequencers = {r: make(v, ctx) for r, v in ctx.robots.items() if r not in ctx.excluded}
        load(sequencers, subtasks, allocation)
        return sequencers, self.adapter(ctx) if self.adaptive else None


@dataclass
class _Pricing:
    """Candidate allocations priced in the same imagined worlds."""

    planner: OptimalPlanner
    subtasks: list[Subtask]
    ctx: PlanningContext
    priced: int = 0

    def __post_init__(self) -> None:
        im, model = self.planner.imagination, self.planner.settings.model
        self.worlds = sample_worlds([st.object for st in self.subtasks], self.ctx, model,
                                    im.worlds, self.planner.seed + im.seed)
        self.table = estimates(self.subtasks, self.ctx, model, self.planner.settings.fused)
        self.allowed = eligible(self.table, self.planner.settings.min_success)

    def choice(self, alloc: Allocation) -> bool:
        """Whether some subtask of ``alloc`` could go to another eligible robot."""
        return any(r != a.robot for sid, a in alloc.items() for r in self.allowed.get(sid, []))

    def score(self, allocation: Allocation) -> float:
        self.priced += 1
        p = self.planner
        return expected_run(lambda a: p.imagined(self.subtasks, self.ctx, a), allocation,
                            self.subtasks, self.ctx, p.settings.model, self.worlds,
                            p.seed + p.imagination.seed)

    def improve(self, alloc: Allocation, score: float) -> tuple[Allocation, float]:
        """Single-subtask moves to another eligible robot and swaps, the most loaded robot's
        first, each kept when it lowers the score, until none does or the budget is spent."""
        budget, tried = self.planner.imagination.evaluations, set()
        improved = True
        while improved and self.priced < budget:
            improved = False
            for cand in self._moves(alloc):
                key = tuple(sorted(_robots(cand).items()))
                if key in tried:
                    continue
                if self.priced >= budget:
                    break
                tried.add(key)
                s = self.score(cand)
                if s < score - 1e-9:
                    score, alloc, improved = s, cand, True
                    break
        return alloc, score

    def _moves(self, alloc: Allocation) -> list[Allocation]:
        """Every single-subtask move and every swap of two subtasks' robots (each robot
        eligible for the other's), those from the robot with the most expected seconds first."""
        load: dict[str, float] = {}
        for sid, given in alloc.items():
            load[given.robot] = load.get(given.robot, 0.0) + self.table[sid][given.robot].cost
        out: list[tuple[float, int, Allocation]] = []
        for st in self.subtasks:
            a = alloc.get(st.id)
            if a is None:
                continue
            for robot in self.allowed.get(st.id, []):
                if robot != a.robot:
                    out.append((-load[a.robot], 0, {**alloc, st.id: self._to(st, a, robot)}))
            for other in self.subtasks:
                b = alloc.get(other.id)
                if b is not None and b.robot != a.robot and load[a.robot] >= load[b.robot] and \
                        b.robot in self.allowed.get(st.id, []) and \
                        a.robot in self.allowed.get(other.id, []):
                    swapped = {st.id: self._to(st, a, b.robot), other.id: self._to(other, b, a.robot)}
                    out.append((-load[a.robot], 1, {**alloc, **swapped}))
        return [cand for *_, cand in sorted(out, key=lambda x: (x[0], x[1]))]

    def _to(self, st: Subtask, a: Assignment, robot: str) -> Assignment:
        """``a`` given to ``robot`` (estimates dropped: the run fills them in)."""
        known = self.ctx.robots[robot].knowledge.knows(st.object)
        return a.model_copy(update={"robot": robot, "unknown": not known, "expected_cost": None,
                                    "success_probability": None})


def _robots(alloc: Allocation) -> dict[str, str]:
    return {sid: a.robot for sid, a in alloc.items()}


def _explained(alloc: Allocation, solver: Allocation, chosen: str, scores: dict[str, float],
               worlds: int) -> Allocation:
    """Each assignment of the kept allocation with why it was kept: the expected makespans of
    the candidates in ``worlds`` imagined runs."""
    others = "; ".join(f"{k} {v:.0f} s" for k, v in scores.items() if k != chosen)
    why = (f"{chosen} allocation kept: expected makespan {scores[chosen]:.0f} s in {worlds} "
           f"imagined runs" + (f" ({others})" if others else ""))
    out: Allocation = {}
    for sid, a in alloc.items():
        base = solver.get(sid)
        detail = base.reason if base is not None and base.robot == a.robot else a.reason
        out[sid] = Assignment(robot=a.robot, unknown=a.unknown, scores=a.scores,
                              reason=f"{why}; {detail}",
                              expected_cost=base.expected_cost if base and base.robot == a.robot
                              else None,
                              success_probability=base.success_probability
                              if base and base.robot == a.robot else None)
    return out
