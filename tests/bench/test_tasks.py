"""Experiment 1 task sets: the paper's protocol, varied wording, seeded; JSONL io."""

from __future__ import annotations

import re
from collections import Counter
from pathlib import Path

import pytest

from onsite.bench.taskio import read_tasks, write_tasks
from onsite.bench.tasks import Task, generate_tasks
from onsite.bench.wording import VERBS
from onsite.errors import UsageError
from onsite.limits import MAX_TASKS, MAX_TASKS_BYTES
from onsite.planning.decompose.lexicon import Lexicon
from onsite.scenario import Scenario


def _floor(house: Scenario, obj: str) -> str:
    return house.zones_holding(house.objects[obj].room)[0]


def test_the_paper_protocol(house: Scenario) -> None:
    tasks = generate_tasks(house, seed=0)
    assert Counter(t.type for t in tasks) == {"random": 20, "hard": 10, "commonsense": 10, "mixed": 10}
    singles = [t.objects[0] for t in tasks if t.type == "random"]
    assert all(len(t.objects) == 1 for t in tasks if t.type == "random")
    assert Counter(_floor(house, o) for o in singles) == {"1F": 10, "2F": 10}
    assert len(set(singles)) == 20
    for t in tasks:
        if t.type == "random":
            continue
        assert sorted(_floor(house, o) for o in t.objects) == ["1F", "2F"]
        kinds = sorted(str(house.objects[o].placement) for o in t.objects)
        expected = {"hard": ["hard", "hard"], "commonsense": ["commonsense", "commonsense"],
                    "mixed": ["commonsense", "hard"]}[t.type]
        assert kinds == expected, t


def test_sentences_name_exactly_their_objects_in_varied_words(house: Scenario) -> None:
    tasks = generate_tasks(house, seed=3)
    lexicon = Lexicon({o.id: list(o.aliases) for o in house.objects.values()})
    assert all(lexicon.find(t.instruction) == t.objects for t in tasks)
    text = " ".join(t.instruction.lower() for t in tasks)
    assert sum(v in text for v in VERBS) >= 4
    assert len({t.instruction.split()[0] for t in tasks}) >= 4
    assert any(o.replace("_", " ") not in t.instruction.lower() for t in tasks for o in t.objects)


def test_seeded(house: Scenario) -> None:
    assert generate_tasks(house, 7) == generate_tasks(house, 7)
    assert generate_tasks(house, 7) != generate_tasks(house, 8)


def test_jsonl_round_trip(house: Scenario, tmp_path: Path) -> None:
    tasks = generate_tasks(house, 1)
    path = tmp_path / "tasks.jsonl"
    write_tasks(tasks, path)
    assert len(path.read_text().splitlines()) == 50
    assert read_tasks(path, house) == tasks


@pytest.mark.parametrize(("line", "message"), [
    ("{not json", "not valid JSON"),
    ('["a list"]', "expected an object"),
    ('{"id": "x", "type": "random", "instruction": "find it"}', "objects"),
    ('{"id": "x", "type": "random", "instruction": "find it", "objects": []}', "objects"),
    ('{"id": "x", "type": "random", "instruction": "find the moon", "objects": ["moon"]}',
     r"unknown object\(s\) moon"),
    ('{"id": "t1", "type": "random", "instruction": "find apple", "objects": ["apple"]}',
     "duplicate task id"),
])
def test_bad_lines_name_file_and_line(house: Scenario, tmp_path: Path, line: str, message: str) -> None:
    good = Task(id="t1", type="random", instruction="find apple", objects=["apple"])
    path = tmp_path / "bad.jsonl"
    path.write_text(good.model_dump_json() + "\n\n" + line + "\n")
    with pytest.raises(UsageError, match=message) as err:
        read_tasks(path, house)
    assert str(err.value).startswith(f"{path}:3:")


def test_missing_and_empty_files(tmp_path: Path) -> None:
    with pytest.raises(UsageError, match="cannot read"):
        read_tasks(tmp_path / "nope.jsonl")
    (tmp_path / "empty.jsonl").write_text("\n")
    with pytest.raises(UsageError, match="no tasks"):
        read_tasks(tmp_path / "empty.jsonl")


@pytest.mark.parametrize(("line", "message"), [
    ('{"id": "x", "type": " ", "instruction": "find apple", "objects": ["apple"]}',
     "type: Value error, a type label is printable text"),
    ('{"id": "x", "type": "two\\nlines", "instruction": "find apple", "objects": ["apple"]}',
     "type: Value error, a type label is printable text"),
    ('{"id": "x", "type": "random", "instruction": "find apple", "objects": ["apple"], "note": 1}',
     "note: Extra inputs are not permitted"),
    ('{"id": "x", "type": "random", "instruction": "' + "a" * 2001 + '", "objects": ["apple"]}',
     "instruction: String should have at most 2000 characters"),
    ('{"id": ' + "9" * 5000 + "}", "not valid JSON"),
    ('{"id": ' + "[" * 100_000 + "]" * 100_000 + "}", "not valid JSON"),
    ('{"id": "x", "objects": ' + "[" * 40 + "]" * 40 + "}", "nested deeper than"),
])
def test_lines_that_used_to_pass_or_crash(tmp_path: Path, line: str, message: str) -> None:
    path = tmp_path / "bad.jsonl"
    path.write_text(line + "\n")
    with pytest.raises(UsageError, match=re.escape(message)) as err:
        read_tasks(path)
    assert str(err.value).startswith(f"{path}:1:") and "\n" not in str(err.value)


def test_files_too_big_or_not_utf8(tmp_path: Path) -> None:
    latin1 = tmp_path / "latin1.jsonl"
    latin1.write_bytes(b'{"id": "caf\xe9"}\n')
    with pytest.raises(UsageError, match="not UTF-8 text"):
        read_tasks(latin1)
    big = tmp_path / "big.jsonl"
    big.write_text(" " * (MAX_TASKS_BYTES + 1))
    with pytest.raises(UsageError, match=f"the limit is {MAX_TASKS_BYTES:,} bytes"):
        read_tasks(big)
    many = tmp_path / "many.jsonl"
    many.write_text("".join(Task(id=f"t{i}", type="random", instruction="find apple",
                                 objects=["apple"]).model_dump_json() + "\n"
                            for i in range(MAX_TASKS + 1)))
    with pytest.raises(UsageError, match=f"more than {MAX_TASKS:,} tasks"):
        read_tasks(many)
