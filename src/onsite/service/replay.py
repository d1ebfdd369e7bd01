"""A task on the replay page (``onsite.viz``): its robots on the floor plan and its timeline,
from its result once ended, from its steps so far while it runs."""

from __future__ import annotations

from onsite.execution.trace import RobotTrace
from onsite.knowledge import KnowledgeSet
from onsite.runs import RunResult
from onsite.service.tasks import Task
from onsite.site import Site


def task_page(task: Task, site: Site, knowledge: KnowledgeSet) -> str:
    """The replay page of ``task`` on the site and knowledge the robots report now."""
    from onsite.viz import build_replay, render_page

    run = task.result or so_far(task, site)
    robots = {r: t for r, t in run.robots.items() if r in site.robots}
    return render_page(build_replay(run.model_copy(update={"robots": robots}), site, knowledge))


def so_far(task: Task, site: Site) -> RunResult:
    """A running task as a run of the steps it has finished so far (nothing delivered yet)."""
    assert task.plan is not None
    traces: dict[str, RobotTrace] = {r: RobotTrace() for r in task.robots}
    for s in task.steps:
        traces.setdefault(s.robot, RobotTrace()).steps.append(s.step)
    plan = task.plan.decomposition
    return RunResult(instruction=task.instruction, scenario=site.name, planner=task.planner,
                     knowledge="reported by the robots", status=plan.status,
                     notes=["in progress: the steps finished so far"], subtasks=plan.subtasks,
                     allocation=task.plan.allocation, robots=traces, results=[], delivered=[],
                     undelivered=[st.object for st in plan.subtasks], halted=[], success=False,
                     makespan=max((t.end for t in traces.values()), default=0.0), clock="wall",
                     started_at=task.started, llm={}, seed=0)
