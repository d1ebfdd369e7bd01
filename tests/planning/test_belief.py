"""Bayesian search: a miss lowers a place's probability and the search order follows; capacity."""

from __future__ import annotations

from pathlib import Path

import pytest

from helpers import knowledge_for, tiny_scenario
from onsite.context import RobotView, planning_view
from onsite.core.skills import Outcome, Skill, SkillCall
from onsite.planning.allocate.cost import CostModel
from onsite.planning.sequence.belief import Belief
from onsite.planning.sequence.belief_sequencer import BeliefSequencer, Board
from onsite.planning.types import make_subtasks

PLACES = ["a_hall", "a_kitchen", "a_den"]


def _view(tmp_path: Path, row: dict[str, tuple[float, dict[str, float]]]) -> RobotView:
    sc = tiny_scenario(tmp_path)
    ks = {"r1": knowledge_for("r1", PLACES, row), "r2": knowledge_for("r2", ["b_hall"], {})}
    return planning_view(sc.site, ks).robots["r1"]


def test_a_miss_lowers_the_place_by_bayes_rule(tmp_path: Path) -> None:
    view = _view(tmp_path, {"apple": (0.2, {"a_den": 0.6, "a_kitchen": 0.4})})
    b = Belief.prior(view, "apple", CostModel(seen_prior=1.0))
    b.missed("a_den", miss_rate=0.2)
    # P(den | not seen at den) = 0.6 * 0.2 / (0.6 * 0.2 + 0.4) = 0.2307...
    assert b.places["a_den"] == pytest.approx(0.12 / 0.52, rel=1e-2)
    assert b.places["a_kitchen"] == pytest.approx(0.4 / 0.52, rel=1e-2)


def test_belief_update_changes_the_search_order(tmp_path: Path) -> None:
    view = _view(tmp_path, {"apple": (0.2, {"a_den": 0.6, "a_kitchen": 0.4})})
    b = Belief.prior(view, "apple", CostModel())
    assert b.next_place(view, "a_hall", 0.05) == "a_den"
    b.missed("a_den", 0.2)
    assert b.next_place(view, "a_den", 0.05) == "a_kitchen"
    # a detector that rarely misses: one miss is nearly proof; an unreliable one: look again
    sure, shaky = Belief.prior(view, "apple", CostModel()), Belief.prior(view, "apple", CostModel())
    sure.missed("a_den", 0.01)
    shaky.missed("a_den", 0.9)
    assert sure.order()[0] == "a_kitchen" and shaky.order()[0] == "a_den"


def _run(seq: BeliefSequencer, world: dict[str, str]) -> list[str]:
    """Drive a sequencer against a tiny perfect world; the calls made."""
    return _full_hands_run(seq, world, holds=1_000)


def test_the_sequencer_looks_elsewhere_after_a_miss(tmp_path: Path) -> None:
    view = _view(tmp_path, {"apple": (0.2, {"a_den": 0.6, "a_kitchen": 0.4})})
    seq = BeliefSequencer(view, model=CostModel(miss_rate=0.2))
    seq.add(make_subtasks(["apple"])[0])
    calls = _run(seq, {"apple": "a_kitchen"})
    assert calls[:4] == ["navigation (a_den)", "object_detection (apple)", "navigation (a_kitchen)",
                         "object_detection (apple)"]
    assert seq.results()[0].status == "delivered"


def test_capacity_two_collects_both_then_delivers_once(tmp_path: Path) -> None:
    from dataclasses import replace

    view = _view(tmp_path, {"apple": (0.2, {"a_den": 1.0}), "cup": (0.2, {"a_den": 1.0})})
    seq = BeliefSequencer(replace(view, capacity=2))
    for st in make_subtasks(["apple", "cup"]):
        seq.add(st)
    calls = _run(seq, {"apple": "a_den", "cup": "a_den"})
    assert calls == ["navigation (a_den)", "object_detection (apple)", "pick (apple)",
                     "object_detection (cup)", "pick (cup)", "navigation (a_hall)",
                     "place (a_hall)", "place (a_hall)"]
    assert [r.status for r in seq.results()] == ["delivered", "delivered"]


def test_a_sighting_on_the_board_is_searched_first(tmp_path: Path) -> None:
    view = _view(tmp_path, {"apple": (0.2, {"a_den": 1.0})})
    seq = BeliefSequencer(view, board=Board(found={"apple": "a_kitchen"}))
    seq.add(make_subtasks(["apple"])[0])
    assert str(seq.next_call()) == "navigation (a_kitchen)"


def test_halting_while_carrying_loses_every_carried_object(tmp_path: Path) -> None:
    from dataclasses import replace

    view = _view(tmp_path, {"apple": (0.2, {"a_den": 1.0}), "cup": (0.2, {"a_den": 1.0})})
    seq = BeliefSequencer(replace(view, capacity=2))
    for st in make_subtasks(["apple", "cup", "pear"]):
        seq.add(st)
    for ok in (True,) * 5:  # den, detect, pick apple, detect, pick cup
        call = seq.next_call()
        assert call is not None
        seq.observe(call, Outcome.success() if ok else Outcome.failure("x"))
    left = seq.drop_unfinished()
    assert [st.object for st in left] == ["pear"]
    assert all("lost in transit" in (r.reason or "") for r in seq.results())


def test_detection_call_skills(tmp_path: Path) -> None:
    view = _view(tmp_path, {"apple": (0.2, {"a_den": 1.0})})
    seq = BeliefSequencer(view)
    seq.add(make_subtasks(["apple"])[0])
    call = seq.next_call()
    den = view.map.pose("a_den")
    assert den is not None  # no learned pose here: the room's
    assert call == SkillCall(skill=Skill.NAVIGATION, argument="a_den", pose=den)


def _full_hands_run(seq: BeliefSequencer, world: dict[str, str], holds: int) -> list[str]:
    """Drive ``seq`` against a robot that really carries at most ``holds`` objects: a pick
    beyond that is refused as hands full."""
    from onsite.core.skills import OutcomeKind

    calls: list[str] = []
    here, held = seq.view.start, list[str]()
    for _ in range(60):
        call = seq.next_call()
        if call is None:
            break
        calls.append(str(call))
        out = Outcome.success()
        if call.skill is Skill.NAVIGATION:
            here = call.argument
        elif call.skill is Skill.OBJECT_DETECTION and world.get(call.argument) != here:
            out = Outcome.failure("object not detected")
        elif call.skill is Skill.PICK and len(held) >= holds:
            out = Outcome.failure("hands full", kind=OutcomeKind.HANDS_FULL)
        elif call.skill is Skill.PICK:
            held.append(world.pop(call.argument))
        elif call.skill is Skill.PLACE:
            held.clear()
        seq.observe(call, out)
    return calls


def test_full_hands_deliver_first_then_come_back_without_a_retry(tmp_path: Path) -> None:
    from dataclasses import replace

    view = _view(tmp_path, {"apple": (0.2, {"a_den": 1.0}), "cup": (0.2, {"a_den": 1.0})})
    seq = BeliefSequencer(replace(view, capacity=2))  # it was told two; it holds one
    for st in make_subtasks(["apple", "cup"]):
        seq.add(st)
    calls = _full_hands_run(seq, {"apple": "a_den", "cup": "a_den"}, holds=1)
    assert calls == ["navigation (a_den)", "object_detection (apple)", "pick (apple)",
                     "object_detection (cup)", "pick (cup)",  # refused once: no retry
                     "navigation (a_hall)", "place (a_hall)",  # the apple delivered first
                     "navigation (a_den)", "object_detection (cup)", "pick (cup)",
                     "navigation (a_hall)", "place (a_hall)"]
    assert [r.status for r in seq.results()] == ["delivered", "delivered"]


def test_hands_full_of_something_else_end_the_subtask_at_once(tmp_path: Path) -> None:
    view = _view(tmp_path, {"apple": (0.2, {"a_den": 0.7, "a_kitchen": 0.3})})
    seq = BeliefSequencer(view)
    seq.add(make_subtasks(["apple"])[0])
    calls = _full_hands_run(seq, {"apple": "a_den"}, holds=0)
    assert calls == ["navigation (a_den)", "object_detection (apple)", "pick (apple)"]
    result = seq.results()[0]
    assert result.status == "failed" and "hands are full" in (result.reason or "")
    assert "seen at a_den" in (result.reason or "")
