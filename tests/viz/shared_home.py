"""A run where robots share rooms and one of them halts: robot1 and robot2 share the ground
floor, the scout starts in robot1's start room, and robot1 halts after its first pick."""

from __future__ import annotations

from functools import cache

from onsite.knowledge_sets import resolve_knowledge
from onsite.pipeline import RunResult, run_simulated
from onsite.planning.planners.registry import make_planner
from onsite.scenario import Scenario, load_scenario
from onsite.sim.faults import parse_faults
from onsite.viz import Replay, build_replay

SHARED_REQUEST = "Bring the kettle, the stapler and the umbrella"


@cache
def shared_home() -> Scenario:
    return load_scenario("shared_floor_home")


@cache
def shared_run() -> RunResult:
    """robot1 halts holding the kettle in the kitchen; robot2 joins the scout in the entrance."""
    sc = shared_home()
    return run_simulated(SHARED_REQUEST, sc, resolve_knowledge("learned", sc, seed=0),
                         make_planner("optimal", seed=0), seed=0,
                         knowledge_name="learned", faults=parse_faults(["robot1:halt-after-pick"], sc))


@cache
def shared_replay() -> Replay:
    sc = shared_home()
    return build_replay(shared_run(), sc.site, resolve_knowledge("learned", sc, seed=0), "kettle")
