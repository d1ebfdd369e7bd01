"""What a knowledge file is unsure of: a shared name, two places in one, one place in two."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from onsite.core.skills import Pose
from onsite.knowledge import Place, RobotKnowledge, save_knowledge
from onsite.knowledge_sets import paper_tables
from onsite.spatial_concepts.diagnose import diagnose, teach_next


def _place(name: str, words: dict[str, float], *spots: tuple[float, float]) -> Place:
    return Place(id=name, name=name, words=words, poses=[Pose(x=x, y=y) for x, y in spots])


def _doubtful() -> RobotKnowledge:
    """kitchen and galley share "kitchen"; den and study sit 0.5 m apart; hall spans 9 m."""
    return RobotKnowledge(robot="r1", places=[
        _place("kitchen", {"kitchen": 0.6, "sink": 0.4}, (0.0, 0.0)),
        _place("galley", {"kitchen": 0.5, "galley": 0.5}, (5.0, 0.0)),
        _place("den", {"den": 1.0}, (10.0, 0.0)),
        _place("study", {"study": 1.0}, (10.5, 0.0)),
        _place("hall", {"hall": 1.0}, (20.0, 0.0), (29.0, 0.0))])


def test_each_kind_of_doubt_is_found_and_said() -> None:
    found = diagnose(_doubtful())
    assert [(f.kind, f.places) for f in found] == [
        ("shared name", ("kitchen", "galley")), ("close places", ("den", "study")),
        ("spread place", ("hall",))]
    assert found[0].detail.startswith("'kitchen' names kitchen (0.60) and galley (0.50)")
    assert found[1].detail.startswith("den and study are 0.5 m apart")
    assert found[2].detail.startswith("hall holds 2 regions up to 9.0 m apart")
    assert teach_next(found) == "kitchen"


def test_synonyms_of_one_place_are_no_doubt() -> None:
    assert all(diagnose(k) == [] for k in paper_tables().values())
    assert teach_next([]) is None


def test_knowledge_check_on_a_file(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    from onsite.cli import run_cli

    [path] = save_knowledge({"r1": _doubtful()}, tmp_path)
    assert run_cli(["knowledge", "check", str(path), "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["r1"]["teach_next"] == "kitchen" and len(out["r1"]["findings"]) == 3
