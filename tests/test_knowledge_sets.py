"""Named knowledge sets: learned, learned:VISITS, paper_tables, paths."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from onsite.errors import UsageError
from onsite.knowledge import save_knowledge
from onsite.knowledge_sets import (
    knowledge_set_forms,
    knowledge_set_names,
    paper_tables,
    resolve_knowledge,
)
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


def test_set_names_are_listed_and_an_unknown_one_suggests_the_closest() -> None:
    assert knowledge_set_names() == ["learned", "paper_tables"]
    assert knowledge_set_forms() == ["learned", "learned:VISITS", "paper_tables"]
    with pytest.raises(UsageError, match=r"unknown knowledge set 'tables' \(did you mean "
                                         r"'paper_tables'\?\): use one of learned, paper_tables;"
                                         " learned:VISITS") as err:
        resolve_knowledge("tables", SCENARIO)
    assert err.value.param == "knowledge" and "--" not in str(err.value)


def test_paper_tables_take_no_argument() -> None:
    with pytest.raises(UsageError, match="paper_tables takes nothing after ':'"):
        resolve_knowledge("paper_tables:3", SCENARIO)


def test_listing_sets_imports_neither_the_learner_nor_a_scenario() -> None:
    code = ("import sys; from onsite.knowledge_sets import knowledge_set_names; knowledge_set_names();"
            " print(sorted(m for m in ('numpy', 'onsite.scenario', 'onsite.spatial_concepts')"
            " if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"
