"""Named knowledge sets: learned, learned:VISITS, paper_tables, paths."""

from __future__ import annotations

from pathlib import Path

import pytest

from onsite.errors import UsageError
from onsite.knowledge import save_knowledge
from onsite.knowledge_sets import paper_tables, resolve_knowledge
from onsite.scenario import load_scenario

SCENARIO = load_scenario("paper_house")


def test_paper_tables_are_the_papers() -> None:
    k = paper_tables()
    assert k["robot1"].place_names() == ["entrance", "dining", "living_room", "office_room",
                                         "kitchen"]
    assert k["robot2"].objects["banana"].presence["parent_room"] == pytest.approx(0.668, abs=1e-3)
    assert len(k["robot1"].objects) + len(k["robot2"].objects) == 24


def test_fewer_visits_give_weaker_knowledge() -> None:
    weak = resolve_knowledge("learned:2", SCENARIO, seed=0)
    full = resolve_knowledge("learned", SCENARIO, seed=0)
    assert weak["robot1"].source["observations"] < full["robot1"].source["observations"]


@pytest.mark.parametrize("spec", ["learned:0", "learned:x", "tables"])
def test_bad_specs_say_what_to_use(spec: str) -> None:
    with pytest.raises(UsageError, match="learned"):
        resolve_knowledge(spec, SCENARIO)


def test_a_folder_of_files_round_trips(tmp_path: Path) -> None:
    save_knowledge(paper_tables(), tmp_path)
    loaded, original = resolve_knowledge(str(tmp_path), SCENARIO), paper_tables()
    for robot, k in original.items():
        assert loaded[robot].place_names() == k.place_names()
        for obj, row in k.objects.items():
            assert loaded[robot].objects[obj].presence == pytest.approx(row.presence)


def test_knowledge_for_every_robot_is_required(tmp_path: Path) -> None:
    save_knowledge({"robot1": paper_tables()["robot1"]}, tmp_path)
    with pytest.raises(UsageError, match="robot2"):
        resolve_knowledge(str(tmp_path), SCENARIO)
