"""Every reader of a file onsite wrote (run journals, saved runs, knowledge, scenarios) is total:
whatever the bytes, it returns a valid value or raises one UsageError line, nothing else."""

from __future__ import annotations

import json
import random
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
import yaml
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from helpers import cli_one_line_error, loads_or_one_line, tiny_knowledge, tiny_scenario_dict
from onsite.core.skills import Outcome, Skill, SkillCall
from onsite.fleet.run.journal import (
    CallAnswered,
    CallSent,
    Journal,
    PlanMade,
    RunEnded,
    RunStarted,
    read_journal,
)
from onsite.knowledge import load_knowledge_file
from onsite.knowledge_sets import paper_tables
from onsite.limits import MAX_SEED
from onsite.pipeline import RunResult, run_simulated
from onsite.planning import Decomposition
from onsite.planning.planners.registry import make_planner
from onsite.scenario import load_scenario
from onsite.viz.runfile import read_run

Reader = Callable[[Path], object]


@pytest.fixture(scope="module")
def run() -> RunResult:
    return run_simulated("find the banana", load_scenario("paper_house"), paper_tables(),
                         make_planner("grounded"), knowledge_name="paper_tables")


def _journal(run: RunResult, path: Path) -> bytes:
    journal = Journal(path)
    journal.write(RunStarted(instruction=run.instruction, planner=run.planner, fleet="f", seed=0))
    journal.write(PlanMade(instruction=run.instruction, planner=run.planner,
                           decomposition=Decomposition(subtasks=run.subtasks, status=run.status),
                           allocation=run.allocation))
    journal.write(CallSent(robot="robot2", id="c1", incarnation="i1",
                           call=SkillCall(skill=Skill.NAVIGATION, argument="kitchen")))
    journal.write(CallAnswered(robot="robot2", id="c1", outcome=Outcome.success()))
    journal.write(RunEnded(success=True))
    journal.close()
    return path.read_bytes()


@pytest.fixture(scope="module")
def samples(run: RunResult, tmp_path_factory: pytest.TempPathFactory) -> dict[str, tuple[Reader, bytes]]:
    """Each reader and a small valid file of its kind."""
    tmp = tmp_path_factory.mktemp("valid")
    return {
        "journal": (read_journal, _journal(run, tmp / "run.jsonl")),
        "run": (read_run, run.model_dump_json().encode()),
        "knowledge": (load_knowledge_file, tiny_knowledge()["r2"].to_json(indent=None).encode()),
        "scenario": (lambda p: load_scenario(str(p)), yaml.safe_dump(tiny_scenario_dict()).encode()),
    }


KINDS = ["journal", "run", "knowledge", "scenario"]
SUFFIX = {"journal": ".jsonl", "run": ".json", "knowledge": ".json", "scenario": ".yaml"}


def _read(read: Reader, path: Path, data: bytes) -> object | None:
    path.write_bytes(data)
    return loads_or_one_line(read, path)


@pytest.mark.parametrize("kind", KINDS)
def test_the_valid_sample_reads(samples: dict[str, tuple[Reader, bytes]], kind: str,
                                tmp_path: Path) -> None:
    read, data = samples[kind]
    assert _read(read, tmp_path / f"f{SUFFIX[kind]}", data) is not None


@pytest.mark.parametrize("kind", KINDS)
def test_every_truncation_reads_or_is_one_line(samples: dict[str, tuple[Reader, bytes]], kind: str,
                                               tmp_path: Path) -> None:
    read, data = samples[kind]
    path = tmp_path / f"f{SUFFIX[kind]}"
    for end in range(len(data)):
        _read(read, path, data[:end])


@pytest.mark.parametrize("kind", KINDS)
def test_random_bytes_and_flipped_bytes_are_one_line(samples: dict[str, tuple[Reader, bytes]],
                                                     kind: str, tmp_path: Path) -> None:
    read, data = samples[kind]
    path = tmp_path / f"f{SUFFIX[kind]}"
    rng = random.Random(1234)
    for _ in range(80):
        _read(read, path, rng.randbytes(rng.randrange(0, 600)))
        flipped = bytearray(data)
        for _ in range(rng.randrange(1, 4)):
            flipped[rng.randrange(len(flipped))] = rng.randrange(256)
        _read(read, path, bytes(flipped))


def _nested(kind: str, depth: int) -> bytes:
    deep = "[" * depth + "]" * depth
    if kind == "journal":
        return ('{"kind": "run", "instruction": "x", "planner": "p", "fleet": "f", "seed": 0, '
                f'"extra": {deep}}}\n').encode()
    return deep.encode() if kind != "scenario" else f"name: {deep}\n".encode()


@pytest.mark.parametrize("kind", KINDS)
@pytest.mark.parametrize("depth", [40, 1_000, 100_000])
def test_deep_nesting_is_one_line(samples: dict[str, tuple[Reader, bytes]], kind: str, depth: int,
                                  tmp_path: Path) -> None:
    read = samples[kind][0]
    assert _read(read, tmp_path / f"f{SUFFIX[kind]}", _nested(kind, depth)) is None


@pytest.mark.parametrize("kind", KINDS)
def test_a_huge_file_or_number_is_one_line(samples: dict[str, tuple[Reader, bytes]], kind: str,
                                           tmp_path: Path) -> None:
    read = samples[kind][0]
    path = tmp_path / f"f{SUFFIX[kind]}"
    assert _read(read, path, b" " * 30_000_000 + b"{}") is None
    assert _read(read, path, b'{"seed": 1' + b"0" * 5_000 + b"}\n") is None
    assert _read(read, path, b'{"seed": 1e400}\n') is None


def _paths(data: Any, at: tuple[Any, ...] = ()) -> list[tuple[Any, ...]]:
    """Every place in ``data`` a value sits (dict keys and list indexes)."""
    found = [at]
    if isinstance(data, dict):
        found += [p for k, v in data.items() for p in _paths(v, (*at, k))]
    elif isinstance(data, list):
        found += [p for i, v in enumerate(data) for p in _paths(v, (*at, i))]
    return found


def _replace(data: Any, at: tuple[Any, ...], value: Any) -> Any:
    if not at:
        return value
    data[at[0]] = _replace(data[at[0]], at[1:], value)
    return data


ODD = st.one_of(st.none(), st.booleans(), st.integers(-2**80, 2**80), st.floats(allow_nan=False),
                st.text(max_size=20), st.lists(st.integers(), max_size=3),
                st.dictionaries(st.text(max_size=5), st.integers(), max_size=3),
                st.sampled_from([-5, 2**32, 2**70, 1e308, -1e308, 0.5, "", "\x00"]))


@settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(where=st.integers(min_value=0), value=ODD, kind=st.sampled_from(["run", "knowledge", "journal"]))
def test_any_value_anywhere_reads_or_is_one_line(samples: dict[str, tuple[Reader, bytes]], where: int,
                                                 value: Any, kind: str, tmp_path: Path) -> None:
    read, data = samples[kind]
    lines = data.decode().splitlines()
    line = where % len(lines)
    parsed = json.loads(lines[line])
    spots = _paths(parsed)
    lines[line] = json.dumps(_replace(parsed, spots[where % len(spots)], value))
    _read(read, tmp_path / f"fuzz{SUFFIX[kind]}", "\n".join(lines).encode())


@pytest.mark.parametrize("seed", [-5, 2**70, MAX_SEED + 1, 1.5, "3", True, None])
def test_a_run_or_journal_with_a_seed_out_of_range_is_one_line(
        run: RunResult, tmp_path: Path, capsys: pytest.CaptureFixture[str], seed: Any) -> None:
    data = run.model_dump(mode="json")
    data["seed"] = seed
    saved = tmp_path / "run.json"
    saved.write_text(json.dumps(data))
    line = cli_one_line_error(capsys, "view", str(saved), "--html", str(tmp_path / "p.html"))
    assert "seed" in line and not (tmp_path / "p.html").exists()
    journal = tmp_path / "j.jsonl"
    journal.write_text(json.dumps({"kind": "run", "instruction": "x", "planner": "p", "fleet": "f",
                                   "seed": seed}) + "\n")
    assert "seed" in cli_one_line_error(capsys, "run", "--fleet", "--resume", str(journal))


def test_the_largest_seed_is_viewed(run: RunResult, tmp_path: Path) -> None:
    from onsite.cli import run_cli

    saved = tmp_path / "run.json"
    saved.write_text(run.model_copy(update={"seed": MAX_SEED}).model_dump_json())
    assert run_cli(["view", str(saved), "--html", str(tmp_path / "p.html")]) == 0


def test_resume_of_a_file_that_is_no_journal_is_one_line(tmp_path: Path,
                                                         capsys: pytest.CaptureFixture[str]) -> None:
    for content in (b"\x89PNG\r\n\x1a\n", b'{"a": [1, 2', b"[]\n", b'"run"\n', b"{}\n"):
        path = tmp_path / "x.jsonl"
        path.write_bytes(content)
        assert "x.jsonl" in cli_one_line_error(capsys, "run", "--fleet", "--resume", str(path))


def test_a_knowledge_file_of_more_values_than_a_scenario_may_hold_reads(tmp_path: Path) -> None:
    from onsite.knowledge import MAX_PLACES, ObjectPresence, Place, RobotKnowledge
    from onsite.limits import MAX_NODES

    names = [f"place{p}" for p in range(MAX_PLACES)]
    row = {n: 1.0 / len(names) for n in names}
    count = MAX_NODES // (2 * len(names)) + 1  # every presence a key and a value
    knowledge = RobotKnowledge(robot="r", places=[Place(id=n, name=n) for n in names],
                               objects={f"thing{k}": ObjectPresence(marginal=0.5, presence=row)
                                        for k in range(count)})
    path = tmp_path / "r.json"
    path.write_text(knowledge.to_json(indent=None))
    assert len(load_knowledge_file(path)["r"].objects) == count


def test_a_map_file_nested_deeply_is_one_line(tmp_path: Path) -> None:
    from onsite.occupancy import load_map

    path = tmp_path / "map.yaml"
    path.write_text("image: " + "[" * 100_000 + "]" * 100_000 + "\n")
    assert loads_or_one_line(load_map, path) is None
