"""Conformance checks for your own robot backends and planners (like Gymnasium's ``check_env``).

    from onsite.testing import check_backend, check_planner
    check_backend(MyRobot("hsr"), [SkillCall(skill=Skill.NAVIGATION, argument="kitchen")])
    check_planner(MyPlanner(), planning_view(load_scenario("paper_house").site, knowledge))

Each raises ``ConformanceError`` listing every problem found, or returns what it observed.
"""

from __future__ import annotations

import asyncio
import math
from collections.abc import Sequence

from onsite.context import PlanningContext
from onsite.core.skills import Outcome, Skill, SkillCall, Status
from onsite.core.tasks import Subtask
from onsite.errors import OnsiteError
from onsite.execution.backend import AnyBackend, Progress, RobotBackend, Whereabouts, as_async
from onsite.planning.planners.base import PlannerProtocol as Planner
from onsite.planning.types import Decomposition, DecompositionStatus

SEQUENCER_METHODS = ("add", "next_call", "observe", "unfinished", "drop_unfinished", "results")


class ConformanceError(OnsiteError):
    """A backend or planner breaks the contract the executor and the pipeline rely on."""

    def __init__(self, what: str, problems: list[str]) -> None:
        super().__init__(f"{what}: " + "; ".join(problems))
        self.problems = problems


def check_backend(backend: AnyBackend, calls: Sequence[SkillCall], *,
                  deadline: float = 30.0) -> list[Outcome]:
    """Run ``calls`` through the backend's whole lifecycle; every answer must be an Outcome
    with a finite, non-negative duration and, when it failed, a reason."""
    return asyncio.run(_check_backend(backend, list(calls), deadline))


async def _check_backend(backend: AnyBackend, calls: list[SkillCall],
                         deadline: float) -> list[Outcome]:
    problems: list[str] = []
    if not isinstance(getattr(backend, "robot", None), str):
        problems.append("it has no `robot` attribute naming its robot id")
    robot = as_async(backend)
    outcomes: list[Outcome] = []
    try:
        await asyncio.wait_for(robot.setup(), deadline)
        for call in calls:
            out = await asyncio.wait_for(robot.execute(call), deadline)
            problems += _outcome_problems(call, out)
            if isinstance(out, Outcome):
                outcomes.append(out)
        problems += _declared_problems(robot)
        await robot.cancel()
        await asyncio.wait_for(robot.close(), deadline)
    except TimeoutError:
        problems.append(f"a lifecycle call gave no answer within {deadline:g} s")
    except Exception as err:
        problems.append(f"it raised {type(err).__name__}: {err} (return Outcome.failure instead)")
    if problems:
        raise ConformanceError(f"backend {getattr(backend, 'robot', backend)!r}", problems)
    return outcomes


def _declared_problems(backend: RobotBackend) -> list[str]:
    """What a backend declares beyond ``execute``: its expected durations (finite seconds per
    skill), its whereabouts (a room or None, what it holds) and its progress (a Progress)."""
    found = []
    expected = backend.expected
    if expected is not None:
        bad = {k: v for k, v in dict(expected).items() if not isinstance(k, Skill)
               or isinstance(v, bool) or not isinstance(v, int | float)
               or not math.isfinite(v) or v < 0}
        if bad:
            found.append(f"expected {bad}: give finite seconds >= 0 per Skill")
    where = backend.whereabouts()
    if not isinstance(where, Whereabouts):
        found.append(f"whereabouts() returned {type(where).__name__}, not a Whereabouts")
    elif not (where.room is None or isinstance(where.room, str)) or not all(
            isinstance(o, str) for o in where.held):
        found.append(f"whereabouts() {where}: the room is a name or None, held are names")
    said = backend.progress()
    if not isinstance(said, Progress):
        found.append(f"progress() returned {type(said).__name__}, not a Progress")
    return found


def _outcome_problems(call: SkillCall, out: object) -> list[str]:
    if not isinstance(out, Outcome):
        return [f"{call}: returned {type(out).__name__}, not an Outcome"]
    found = []
    if not math.isfinite(out.duration) or out.duration < 0:
        found.append(f"{call}: duration {out.duration} is not a finite number >= 0")
    if out.status is Status.FAILED and not out.reason:
        found.append(f"{call}: failed without a reason")
    return found


def check_planner(planner: Planner, ctx: PlanningContext,
                  instruction: str = "Could you please find an apple and a banana?") -> Decomposition:
    """Plan ``instruction``: subtasks name known labels with unique ids, allocations go to robots
    that can act, every robot's sequencer proposes only its own skills."""
    problems: list[str] = []
    decomposition = planner.decompose(instruction, ctx)
    subtasks = decomposition.subtasks
    if len({st.id for st in subtasks}) != len(subtasks):
        problems.append("decompose returned duplicate subtask ids")
    problems += [f"subtask {st.id} names {st.object!r}, not a known label"
                 for st in subtasks if st.object not in ctx.labels]
    allocation = planner.allocate(subtasks, ctx) if ctx.active() else {}
    problems += [f"allocate gave {sid} to {a.robot!r}, not a robot that can act"
                 for sid, a in allocation.items() if a.robot not in ctx.active()]
    problems += [f"allocate returned {sid}, not one of the subtasks"
                 for sid in allocation if sid not in {st.id for st in subtasks}]
    for st in subtasks[:1]:
        problems += _sequencer_problems(planner, ctx, st)
    usage = planner.llm_usage()
    if not all(isinstance(v, int) for v in usage.values()):
        problems.append("llm_usage must map names to integers")
    if problems:
        raise ConformanceError(f"planner {getattr(planner, 'name', planner)!r}", problems)
    return decomposition


def _sequencer_problems(planner: Planner, ctx: PlanningContext, st: Subtask) -> list[str]:
    found: list[str] = []
    one = Decomposition(subtasks=[st], status=DecompositionStatus.OK)
    for robot, view in ctx.active().items():
        execution = planner.execution(ctx, one, {}, adapt=False)
        seq = execution.sequencers[robot]
        missing = [m for m in SEQUENCER_METHODS if not callable(getattr(seq, m, None))]
        if missing:
            return [f"the sequencer of {robot} lacks {', '.join(missing)}"]
        seq.add(st)
        call = seq.next_call()
        if call is None:
            found.append(f"the sequencer of {robot} proposed nothing for {st.id}")
        elif call.skill not in view.skills:
            found.append(f"the sequencer of {robot} proposed {call}, not one of its skills")
        if st.id not in [t.id for t in seq.drop_unfinished()]:
            found.append(f"the sequencer of {robot} did not hand {st.id} back on drop_unfinished")
    return found
