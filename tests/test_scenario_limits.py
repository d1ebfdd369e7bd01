"""Scenario files that used to crash, hang or pass silently: each is now one line naming the fix."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest

from helpers import tiny_scenario_dict, write_scenario
from onsite import limits
from onsite.errors import UsageError
from onsite.scenario import load_scenario

Mutation = Callable[[dict[str, Any]], None]


def _set(path: str, value: Any) -> Mutation:
    """A mutation setting the value at a dotted path (list indexes as numbers)."""
    def mutate(data: dict[str, Any]) -> None:
        *parents, last = path.split(".")
        node: Any = data
        for key in parents:
            node = node[int(key)] if isinstance(node, list) else node.setdefault(key, {})
        if isinstance(node, list):
            node[int(last)] = value
        else:
            node[last] = value
    return mutate


def _message(tmp_path: Path, mutate: Mutation) -> str:
    data = tiny_scenario_dict()
    mutate(data)
    with pytest.raises(UsageError) as err:
        load_scenario(write_scenario(tmp_path, data))
    msg = str(err.value)
    assert "\n" not in msg and msg.startswith(str(tmp_path / "s.yaml")), msg
    return msg


NAN, INF = float("nan"), float("inf")


@pytest.mark.parametrize(("mutate", "where", "words"), [
    (_set("simulator.failure", {"pick": 1.5}), "simulator.failure.pick", "less than or equal to 1"),
    (_set("simulator.failure", {"pick": -0.1}), "simulator.failure.pick", "greater than or equal to 0"),
    (_set("simulator.failure", {"pick": NAN}), "simulator.failure.pick", "finite number"),
    (_set("simulator.durations", {"pick": -8}), "simulator.durations.pick", "greater than or equal"),
    (_set("simulator.durations", {"pick": NAN}), "simulator.durations.pick", "finite number"),
    (_set("simulator.durations", {"pick": INF}), "simulator.durations.pick", "finite number"),
    (_set("simulator.speed", INF), "simulator.speed", "finite number"),
    (_set("simulator.speed", 0), "simulator.speed", "greater than or equal to 0.01"),
    (_set("learning.visits_per_room", 1e9), "learning.visits_per_room", "less than or equal to 10000"),
    (_set("learning.words_per_session", [5, 1]), "learning.words_per_session", "fewest <= most"),
    (_set("learning.miss_rate", NAN), "learning.miss_rate", "finite number"),
    (_set("zones.0.rooms.0.rect", [0, 0, 1e308, 2]), "zones.0.rooms.0.rect.2: ",
     "less than or equal to 100000"),
    (_set("zones.0.rooms.0.rect", [0, 0, NAN, 2]), "zones.0.rooms.0.rect.2: ", "finite number"),
    (_set("zones.0.rooms.1", {"id": "a_kitchen", "polygon": [[0, 0], [NAN, 1], [1, 1]]}),
     "zones.0.rooms.1.polygon.1.0: ", "finite number"),
])
def test_numbers_out_of_range_or_not_finite(tmp_path: Path, mutate: Mutation, where: str,
                                            words: str) -> None:
    msg = _message(tmp_path, mutate)
    assert where in msg and words in msg, msg


def test_counts_are_limited(tmp_path: Path) -> None:
    many = [{"id": f"o{i}", "room": "a_den"} for i in range(limits.MAX_OBJECTS + 1)]
    msg = _message(tmp_path, _set("objects", many))
    assert "objects" in msg and f"at most {limits.MAX_OBJECTS}" in msg


def test_a_big_file_fails_fast_naming_the_limit(tmp_path: Path) -> None:
    path = tmp_path / "big.yaml"
    path.write_text("# padding\n" * (limits.MAX_SCENARIO_BYTES // 10 + 1))
    with pytest.raises(UsageError, match=f"the limit is {limits.MAX_SCENARIO_BYTES:,} bytes"):
        load_scenario(path)


@pytest.mark.parametrize(("text", "words"), [
    (b"name: caf\xe9\n", "not UTF-8 text (invalid byte at offset 9)"),
    (b"x: " + b"[" * 5000 + b"]" * 5000, "nested"),
    (b"x: " + b"[" * 40 + b"]" * 40, f"nested deeper than {limits.MAX_DEPTH} levels"),
    (b"a: &a [1, 1, 1, 1, 1, 1, 1, 1, 1, 1]\n" + b"".join(
        f"{k}: &{k} [*{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}, *{p}]\n".encode()
        for p, k in zip("abcdefgh", "bcdefghi", strict=True)), "aliases count"),
    (b"when: 2024-02-30\n", "a value cannot be read"),
    (b"n: " + b"9" * 5000 + b"\n", "a value cannot be read"),
    (b"name: x\nzones: [\n", "not valid YAML"),
])
def test_unreadable_files(tmp_path: Path, text: bytes, words: str) -> None:
    path = tmp_path / "s.yaml"
    path.write_bytes(text)
    with pytest.raises(UsageError) as err:
        load_scenario(path)
    assert words in str(err.value) and "\n" not in str(err.value), err.value


def test_a_folder_is_not_a_scenario(tmp_path: Path) -> None:
    with pytest.raises(UsageError, match="unknown scenario"):
        load_scenario(tmp_path)


def test_control_characters_in_ids_stay_on_one_line(tmp_path: Path) -> None:
    msg = _message(tmp_path, _set("robots.0.zone", "C\nD\u2028E"))
    assert "unknown zone" in msg and len(msg.splitlines()) == 1


def test_the_built_in_scenarios_are_within_every_limit() -> None:
    for name in ("paper_house", "robocup_arena"):
        assert load_scenario(name).objects


@pytest.mark.parametrize(("mutate", "said"), [
    (_set("objects.0.id", "app\x1b[2Jle"), "objects.0.id: Value error, id 'app\\x1b[2Jle' has "
                                           "control character U+001B: remove it"),
    (_set("zones.0.rooms.0.words", ["hall\u202e"]), "bidirectional control character U+202E"),
    (_set("objects.0.aliases", ["ap\x00ple"]), "control character U+0000"),
    (_set("robots.0.id", "r\u200b1"), "invisible format character U+200B"),
])
def test_ids_and_words_that_would_act_on_a_terminal_are_refused(tmp_path: Path, mutate: Mutation,
                                                                said: str) -> None:
    assert said in _message(tmp_path, mutate)


@pytest.mark.parametrize(("mutate", "where"), [
    (_set("simulator.speed", "1.0"), "simulator.speed"),
    (_set("simulator.durations", {"pick": True}), "simulator.durations.pick"),
    (_set("simulator.failure", {"pick": "0.1"}), "simulator.failure.pick"),
    (_set("zones.0.rooms.0.rect", [0, 0, "2", 2]), "zones.0.rooms.0.rect.2"),
])
def test_a_bool_or_a_string_is_not_a_number(tmp_path: Path, mutate: Mutation, where: str) -> None:
    msg = _message(tmp_path, mutate)
    assert where in msg and "valid number" in msg, msg
