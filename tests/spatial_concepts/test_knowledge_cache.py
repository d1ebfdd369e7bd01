from __future__ import annotations

import json
from pathlib import Path

import pytest

from onsite.cache_dirs import cache_dir
from onsite.scenario import Scenario
from onsite.spatial_concepts import SpatialConceptConfig, knowledge_cache, learned_knowledge


def _files() -> list[Path]:
    return sorted(cache_dir("knowledge").glob("*.json"))


def _renamed(house: Scenario, name: str) -> Scenario:
    return house.model_copy(update={"site": house.site.model_copy(update={"name": name})})


def _forbid_learning(monkeypatch: pytest.MonkeyPatch) -> None:
    def fail(*args: object, **kwargs: object) -> None:
        raise AssertionError("learned again instead of using the cache")

    monkeypatch.setattr(knowledge_cache, "learn_scenario", fail)


def test_learned_once_then_read_from_the_cache(
    house: Scenario, monkeypatch: pytest.MonkeyPatch
) -> None:
    seen: list[tuple[int, int]] = []
    first = learned_knowledge(house, seed=0, visits=4, progress=lambda d, t: seen.append((d, t)))
    assert seen[-1] == (40, 40) and len(_files()) == 1
    _forbid_learning(monkeypatch)
    assert learned_knowledge(house, seed=0, visits=4) == first


def test_key_covers_seed_visits_config_and_scenario(house: Scenario) -> None:
    cfg = SpatialConceptConfig()
    keys = {
        knowledge_cache.cache_key(house, 0, None, cfg),
        knowledge_cache.cache_key(house, 1, None, cfg),
        knowledge_cache.cache_key(house, 0, 30, cfg),
        knowledge_cache.cache_key(house, 0, None, SpatialConceptConfig(alpha=20.0)),
        knowledge_cache.cache_key(_renamed(house, "other"), 0, None, cfg),
    }
    assert len(keys) == 5


@pytest.mark.parametrize(
    "damage",
    [
        lambda text: text[: len(text) // 2],
        lambda text: json.dumps({**json.loads(text), "key": "0" * 64}),
        lambda text: json.dumps({**json.loads(text), "format": 0}),
        lambda text: json.dumps({**json.loads(text), "knowledge": {"robot1": {"robot": 3}}}),
        lambda text: "[]",
    ],
)
def test_a_corrupt_or_stale_file_is_rebuilt(house: Scenario, damage: object) -> None:
    good = learned_knowledge(house, seed=0, visits=3)
    (path,) = _files()
    path.write_text(damage(path.read_text()))  # type: ignore[operator]
    assert learned_knowledge(house, seed=0, visits=3) == good
    assert json.loads(path.read_text())["knowledge"]["robot1"]["robot"] == "robot1"


def test_use_cache_false_neither_reads_nor_writes(house: Scenario) -> None:
    learned_knowledge(house, seed=0, visits=3, use_cache=False)
    assert _files() == []


def test_a_scenario_name_cannot_escape_the_cache_folder(house: Scenario, tmp_path: Path) -> None:
    evil = _renamed(house, "../../../../escape")
    learned_knowledge(evil, seed=0, visits=2)
    (path,) = _files()
    assert path.parent == cache_dir("knowledge") and "escape" in path.name
    assert not list(tmp_path.rglob("escape*.json"))[1:]  # only the one inside the cache


def test_an_unusable_cache_folder_means_learning_without_a_cache(
    house: Scenario, tmp_path: Path, monkeypatch: pytest.MonkeyPatch
) -> None:
    blocker = tmp_path / "not_a_folder"
    blocker.write_text("")
    monkeypatch.setenv("ONSITE_CACHE_DIR", str(blocker))
    k = learned_knowledge(house, seed=0, visits=2)
    assert set(k) == {"robot1", "robot2"}
