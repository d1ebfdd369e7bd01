"""A run as a value: ``RunSpec`` + a robot provider -> ``await run(spec, robots, hooks)`` ->
``RunResult`` (its ``RunStatus``, every object's ``ObjectFate``, the trace)."""

from onsite.runs.hooks import RunHooks
from onsite.runs.result import Fate, ObjectFate, Plan, RunResult, RunStatus
from onsite.runs.robots import RobotProvider, Robots, RobotSession, YourRobots
from onsite.runs.runner import run
from onsite.runs.simulated import SimulatedRobots
from onsite.runs.spec import DeadlinePolicy, GivenPlan, RunSpec, run_spec

__all__ = [
    "DeadlinePolicy", "Fate", "GivenPlan", "ObjectFate", "Plan", "RobotProvider", "RobotSession",
    "Robots", "RunHooks", "RunResult", "RunSpec", "RunStatus", "SimulatedRobots", "YourRobots",
    "run", "run_spec",
]
