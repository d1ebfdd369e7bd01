"""Searchers of one zone share it, a lookout tries a place again when the trip there failed, and
a robot carrying an object delivers it before a search unlikely to succeed in its zone."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from helpers import knowledge_for, tiny_scenario_dict, write_scenario
from onsite.context import PlanningContext, planning_view
from onsite.core.skills import Outcome, Skill, SkillCall
from onsite.planning.planners.lookout import NAV_TRIES, LookoutSequencer
from onsite.planning.planners.optimal import OptimalPlanner
from onsite.planning.planners.sharing import untaken
from onsite.planning.sequence.belief import Belief
from onsite.scenario import load_scenario

ZONE_A = ["a_hall", "a_kitchen", "a_den"]


def _ctx(tmp_path: Path, cup: str = "b_bed") -> PlanningContext:
    sc = load_scenario(write_scenario(tmp_path, tiny_scenario_dict()))
    r1_saw: dict[str, tuple[float, dict[str, float]]] = {"apple": (0.5, {"a_den": 1.0})}
    r2_saw: dict[str, tuple[float, dict[str, float]]] = {}
    (r1_saw if cup in ZONE_A else r2_saw)["cup"] = (0.5, {cup: 1.0})
    ks = {"r1": knowledge_for("r1", ZONE_A, r1_saw),
          "r2": knowledge_for("r2", ["b_hall", "b_bath", "b_bed"], r2_saw)}
    return planning_view(sc.reported_site(), ks)


def test_a_place_another_searcher_took_gives_way_to_one_as_likely(tmp_path: Path) -> None:
    view = _ctx(tmp_path).robots["r1"]
    even = Belief({"a_hall": 0.3, "a_kitchen": 0.3, "a_den": 0.3}, 0.1)
    assert untaken(even, view, "a_hall", "a_kitchen", {"a_kitchen"}) == "a_den"
    assert untaken(even, view, "a_hall", "a_kitchen", set()) == "a_kitchen"
    assert untaken(even, view, "a_hall", "a_kitchen", {"a_kitchen", "a_den"}) == "a_kitchen"
    likelier = Belief({"a_hall": 0.1, "a_kitchen": 0.6, "a_den": 0.2}, 0.1)
    assert untaken(likelier, view, "a_hall", "a_kitchen", {"a_kitchen"}) == "a_kitchen"


def _after_the_apple(tmp_path: Path, cup: str) -> SkillCall | None:
    """r1 (two hands) fetches the apple, then the cup; its call after picking the apple."""
    ctx = _ctx(tmp_path, cup)
    planner = OptimalPlanner(seed=0)
    view = replace(ctx.robots["r1"], capacity=2)
    seq = planner.sequencer(view, ctx)
    assert isinstance(seq, LookoutSequencer)
    subtasks = planner.decompose("bring the apple and the cup", ctx).subtasks
    for st in sorted(subtasks, key=lambda s: s.object != "apple"):
        seq.add(st)
    for expected in (Skill.NAVIGATION, Skill.OBJECT_DETECTION, Skill.PICK):
        call = seq.next_call()
        assert call is not None and call.skill is expected
        seq.observe(call, Outcome.success(duration=1.0))
    return seq.next_call()


def test_carrying_it_delivers_before_a_search_unlikely_in_its_zone(tmp_path: Path) -> None:
    call = _after_the_apple(tmp_path, cup="b_bed")  # r2 saw it in its zone
    assert call is not None and (call.skill, call.argument) == (Skill.NAVIGATION, "a_hall")


def test_carrying_it_searches_on_for_an_object_likely_in_its_zone(tmp_path: Path) -> None:
    call = _after_the_apple(tmp_path, cup="a_kitchen")
    assert call is not None and (call.skill, call.argument) == (Skill.NAVIGATION, "a_kitchen")


def _next_trip(seq: LookoutSequencer) -> str:
    """The lookout's next navigation target (looks on the way miss)."""
    for _ in range(10):
        call = seq.next_call()
        assert call is not None
        if call.skill is Skill.NAVIGATION:
            return call.argument
        seq.observe(call, Outcome.failure("not detected", duration=3.0))
    raise AssertionError("no trip")


def test_a_lookout_tries_a_place_again_when_the_trip_there_failed(tmp_path: Path) -> None:
    ctx = _ctx(tmp_path, cup="b_bed")
    planner = OptimalPlanner(seed=0)
    seq = planner.sequencer(ctx.robots["r1"], ctx)
    assert isinstance(seq, LookoutSequencer)
    cup = next(st for st in planner.decompose("bring the cup", ctx).subtasks)
    seq.look_out(cup, {})
    first = _next_trip(seq)
    for _ in range(NAV_TRIES - 1):
        seq.observe(seq.view.navigation(first), Outcome.failure("path blocked", duration=1.0))
        assert _next_trip(seq) == first
    seq.observe(seq.view.navigation(first), Outcome.failure("path blocked", duration=1.0))
    assert _next_trip(seq) != first
