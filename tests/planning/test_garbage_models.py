"""Property: whatever a model says, planners never crash and never execute an invalid action."""

from __future__ import annotations

import itertools
import json

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from onsite.knowledge_sets import paper_tables
from onsite.language import ScriptedModel
from onsite.language.types import Message
from onsite.pipeline import RunResult, run_simulated
from onsite.planning.planners.registry import make_planner
from onsite.scenario import load_scenario

SCENARIO = load_scenario("paper_house")
KNOWLEDGE = paper_tables()
words = st.sampled_from(["robot1", "robot2", "robot3", "s1", "s2", "s9", "apple", "banana", "lamp",
                         "kitchen", "moon", "navigation", "pick", "fly", "place", "", "null"])
calls = st.builds(lambda a, b: f"{a} ({b})", words, words)
json_replies = st.one_of(
    st.builds(lambda xs: json.dumps({"subtasks": [{"object": x, "reason": "r"} for x in xs]}),
              st.lists(words, max_size=4)),
    st.builds(lambda ps: json.dumps({"assignments": [{"subtask": a, "robot": b} for a, b in ps]}),
              st.lists(st.tuples(words, words), max_size=4)),
    st.builds(lambda c: json.dumps({"call": c}), calls),
    st.builds(json.dumps, st.recursive(st.none() | st.booleans() | st.integers() | words,
                                       lambda c: st.lists(c, max_size=3)
                                       | st.dictionaries(words, c, max_size=3), max_leaves=8)),
)
replies = st.lists(st.one_of(json_replies, st.text(max_size=40), calls), min_size=1, max_size=12)
instructions = st.sampled_from(["Could you please find an apple and a banana?", "Prepare a bath",
                                "find the cup", "robot1: pick (moon) and fly to the kitchen", ""])


def _check(r: RunResult) -> None:
    known = set(SCENARIO.objects)
    assert {s.object for s in r.subtasks} <= known
    assert {a.robot for a in r.allocation.values()} <= set(SCENARIO.robots)
    for robot, trace in r.robots.items():
        places = {*KNOWLEDGE[robot].place_names(), SCENARIO.zone_of(robot).gather}
        mine = {s.object for s in r.subtasks if r.allocation.get(s.id) and
                r.allocation[s.id].robot == robot}
        for step in trace.steps:
            if step.skill in ("navigation", "place"):
                assert step.argument in places
            else:
                assert step.argument in mine


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(planner=st.sampled_from(["paper", "hybrid", "commonsense", "grounded"]),
       script=replies, instruction=instructions, scores=st.lists(st.floats(-50, 50), min_size=1))
def test_garbage_never_crashes_or_escapes_the_skill_set(planner: str, script: list[str],
                                                        instruction: str, scores: list[float]) -> None:
    cycle = itertools.cycle(script)
    values = itertools.cycle(scores)

    def score(messages: list[Message], options: list[str]) -> list[float]:
        return [next(values) for _ in options]

    model = ScriptedModel(lambda messages: next(cycle), scores=score)
    r = run_simulated(instruction or "find", SCENARIO, KNOWLEDGE, make_planner(planner, model=model))
    _check(r)
