"""The grounded sequencer: search order, retries, next place, giving up with a reason."""

from __future__ import annotations

from pathlib import Path

from helpers import tiny_knowledge, tiny_scenario
from onsite.context import planning_view
from onsite.core.skills import Outcome, Skill, SkillCall
from onsite.planning.search import search_order
from onsite.planning.sequence.grounded import GroundedSequencer, Retries, SubtaskStatus
from onsite.planning.types import make_subtasks


def _sequencer(tmp_path: Path, obj: str, robot: str = "r2") -> GroundedSequencer:
    ctx = planning_view(tiny_scenario(tmp_path).site, tiny_knowledge())
    seq = GroundedSequencer(ctx.robots[robot], Retries(navigation=1, object_detection=1, pick=1))
    for st in make_subtasks([obj]):
        seq.add(st)
    return seq


def _step(seq: GroundedSequencer, ok: bool) -> SkillCall:
    call = seq.next_call()
    assert call is not None
    seq.observe(call, Outcome.success() if ok else Outcome.failure("nope"))
    return call


def test_most_likely_place_first_then_distance(tmp_path: Path) -> None:
    ctx = planning_view(tiny_scenario(tmp_path).site, tiny_knowledge())
    assert search_order(ctx.robots["r2"], "cup", "b_hall") == ["b_bath", "b_bed", "b_hall"]
    # an unseen object: every place, nearest first
    assert search_order(ctx.robots["r1"], "pear", "a_den") == ["a_den", "a_kitchen", "a_hall"]


def test_happy_path_is_the_papers_sequence(tmp_path: Path) -> None:
    seq = _sequencer(tmp_path, "sponge")
    calls = [str(_step(seq, True)) for _ in range(5)]
    assert calls == ["navigation (b_bath)", "object_detection (sponge)", "pick (sponge)",
                     "navigation (b_hall)", "place (b_hall)"]
    assert seq.next_call() is None
    assert seq.results()[0].status is SubtaskStatus.DELIVERED


def test_retry_then_next_place(tmp_path: Path) -> None:
    seq = _sequencer(tmp_path, "cup")
    assert str(_step(seq, True)) == "navigation (b_bath)"
    assert str(_step(seq, False)) == "object_detection (cup)"
    assert str(_step(seq, False)) == "object_detection (cup)"  # the one retry
    assert str(seq.next_call()) == "navigation (b_bed)"  # then the next place


def test_pick_retried_within_bound(tmp_path: Path) -> None:
    seq = _sequencer(tmp_path, "sponge")
    _step(seq, True), _step(seq, True)
    assert _step(seq, False).skill is Skill.PICK
    assert _step(seq, True).skill is Skill.PICK
    hall = seq.view.pose_of("b_hall")
    assert hall is not None
    assert seq.next_call() == SkillCall(skill=Skill.NAVIGATION, argument="b_hall", pose=hall)


def test_every_place_exhausted_fails_with_reason(tmp_path: Path) -> None:
    seq = _sequencer(tmp_path, "cup")
    while (call := seq.next_call()) is not None:
        ok = call.skill is Skill.NAVIGATION
        seq.observe(call, Outcome.success() if ok else Outcome.failure("object not detected"))
    res = seq.results()[0]
    assert res.status is SubtaskStatus.FAILED
    assert res.places_tried == ["b_bath", "b_bed", "b_hall"]
    assert "not found in any place" in (res.reason or "")


def test_unreachable_place_is_skipped(tmp_path: Path) -> None:
    seq = _sequencer(tmp_path, "cup")
    assert str(_step(seq, False)) == "navigation (b_bath)"
    assert str(_step(seq, False)) == "navigation (b_bath)"
    assert str(seq.next_call()) == "navigation (b_bed)"


def test_queued_subtasks_can_be_withdrawn_but_not_the_current_one(tmp_path: Path) -> None:
    ctx = planning_view(tiny_scenario(tmp_path).site, tiny_knowledge())
    seq = GroundedSequencer(ctx.robots["r2"])
    for st in make_subtasks(["sponge", "cup"]):
        seq.add(st)
    assert seq.next_call() is not None  # s1 (sponge) is now the current job
    assert [st.id for st in seq.waiting()] == ["s2"]
    assert seq.withdraw("s1") is None
    taken = seq.withdraw("s2")
    assert taken is not None and taken.object == "cup"
    assert seq.waiting() == [] and [st.id for st in seq.unfinished()] == ["s1"]


def test_a_pick_refused_for_full_hands_ends_the_subtask_without_a_retry(tmp_path: Path) -> None:
    from onsite.core.skills import OutcomeKind

    seq = _sequencer(tmp_path, "sponge")
    _step(seq, True), _step(seq, True)  # at the bath, the sponge seen
    pick = seq.next_call()
    assert pick is not None and pick.skill is Skill.PICK
    seq.observe(pick, Outcome.failure("gripper occupied", kind=OutcomeKind.HANDS_FULL))
    assert seq.next_call() is None  # no retry, no other place searched for what was seen
    result = seq.results()[0]
    assert result.status is SubtaskStatus.FAILED
    assert "sponge seen at b_bath, but r2's hands are full" in (result.reason or "")
