"""`onsite learn` and `onsite knowledge plot` through the real entry point."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from helpers import run_main
from onsite.scenario import Scenario
from onsite.spatial_concepts import generate_sessions, write_observations

_run = run_main


def test_learn_prints_tables_and_writes_files(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "k"
    assert _run(monkeypatch, "learn", "--visits", "6", "--out", str(out)) == 0
    printed = capsys.readouterr().out
    assert "robot1" in printed and "living_room" in printed and "parent_room" in printed
    assert sorted(p.name for p in out.iterdir()) == ["robot1.json", "robot2.json"]


def test_learn_json(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                    capsys: pytest.CaptureFixture[str]) -> None:
    assert _run(monkeypatch, "learn", "--visits", "6", "--json", "--out", str(tmp_path)) == 0
    data = json.loads(capsys.readouterr().out)
    assert set(data) == {"robot1", "robot2"} and data["robot2"]["source"]["kind"] == "learned"


def test_learn_from_a_log(house: Scenario, tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                          capsys: pytest.CaptureFixture[str]) -> None:
    log = tmp_path / "robot1.jsonl"
    write_observations(generate_sessions(house, "robot1", visits=10), log)
    rooms = ",".join(house.zone_of("robot1").rooms)
    args = ["learn", "--observations", str(log), "--robot", "hsr", "--place-words", rooms,
            "--json", "--out", str(tmp_path / "k")]
    assert _run(monkeypatch, *args) == 0
    data = json.loads(capsys.readouterr().out)
    assert [p["name"] for p in data["hsr"]["places"]] == house.zone_of("robot1").rooms
    assert (tmp_path / "k" / "hsr.json").is_file()


def test_a_bad_log_is_one_line_and_leaves_outputs_alone(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    out = tmp_path / "k"
    out.mkdir()
    (out / "hsr.json").write_text("previous knowledge")
    log = tmp_path / "bad.jsonl"
    log.write_text('{"x": 1, "y": 2, "words": ["kitchen"]}\n{"x": 1, "words": []}\n')
    args = ["learn", "--observations", str(log), "--robot", "hsr", "--out", str(out)]
    assert _run(monkeypatch, *args) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert err == [f"error: {log}:2: missing field 'y'; every line needs a position x, y"]
    assert [p.name for p in out.iterdir()] == ["hsr.json"]
    assert (out / "hsr.json").read_text() == "previous knowledge"


@pytest.mark.parametrize(
    ("args", "message"),
    [
        (["learn", "--observations", "x.jsonl"], "--observations needs --robot"),
        (["learn", "--robot", "robot1"], "go with --observations"),
        (["knowledge", "plot", "--out", "plot.pdf"], "ending in .png"),
    ],
)
def test_misuse_exits_2(monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str],
                        args: list[str], message: str) -> None:
    assert _run(monkeypatch, *args) == 2
    assert message in capsys.readouterr().err


def test_knowledge_plot_writes_a_png(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    png = tmp_path / "plot.png"
    assert _run(monkeypatch, "knowledge", "plot", "--seed", "0", "--out", str(png)) == 0
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_learn_json_writes_nothing_without_out(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    work = tmp_path / "work"
    work.mkdir()
    monkeypatch.chdir(work)
    assert _run(monkeypatch, "learn", "--visits", "3", "--json") == 0
    assert set(json.loads(capsys.readouterr().out)) == {"robot1", "robot2"}
    assert list(work.iterdir()) == []
    assert _run(monkeypatch, "learn", "--visits", "3") == 0
    assert sorted(p.name for p in (work / "knowledge").iterdir()) == ["robot1.json",
                                                                           "robot2.json"]


def _doc_logs() -> list[str]:
    text = (Path(__file__).parents[2] / "docs" / "observations.md").read_text()
    return re.findall(r"```json\n(.*?)```", text, flags=re.S)


@pytest.mark.parametrize("index", [0, 1])
def test_the_documented_example_logs_learn(
    index: int, tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
    capsys: pytest.CaptureFixture[str],
) -> None:
    log = tmp_path / "log.jsonl"
    log.write_text(_doc_logs()[index])
    args = ["learn", "--observations", str(log), "--robot", "hsr", "--place-words",
            "living_room,kitchen,entrance", "--json"]
    assert _run(monkeypatch, *args) == 0
    data = json.loads(capsys.readouterr().out)
    assert {p["name"] for p in data["hsr"]["places"]} <= {"living_room", "kitchen", "entrance"}


@pytest.mark.parametrize(
    ("line", "option", "message"),
    [
        ('{"x": 1e308, "y": 0, "words": ["a"]}', [], "a position must be a finite number"),
        ('{"x": 1, "y": 0, "words": ["a"]}', ["--robot", "a/b"], "--robot 'a/b': use letters"),
        ('{"x": 1, "y": 0, "words": ["a"]}', ["--out", "{tmp}/file/sub"], "cannot write"),
    ],
)
def test_learn_errors_are_one_line_that_starts_the_output(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str],
    line: str, option: list[str], message: str,
) -> None:
    (tmp_path / "file").write_text("")
    log = tmp_path / "log.jsonl"
    log.write_text(line + "\n")
    extra = [o.replace("{tmp}", str(tmp_path)) for o in option]
    robot = [] if "--robot" in extra else ["--robot", "hsr"]
    assert _run(monkeypatch, "learn", "--observations", str(log), *robot, *extra) == 2
    captured = capsys.readouterr()
    assert captured.err.startswith("error: ") and captured.err.count("\n") == 1
    assert message in captured.err and captured.out == ""


@pytest.mark.parametrize(
    ("command", "content"),
    [
        (["learn", "--robot", "r", "--observations"], b'{"x": 1e999, "y": 0}'),
        (["learn", "--robot", "r", "--observations"], b"\xc3\x28"),
        (["learn", "--robot", "r", "--observations"], b"[" * 50_000),
        (["knowledge", "show", "--knowledge"], b'{"robot": "robot1", "places": 3}'),
        (["knowledge", "show", "--knowledge"], b'{"x": ' + b"7" * 5000 + b"}"),
    ],
)
def test_random_looking_inputs_exit_2_with_one_line(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str],
    command: list[str], content: bytes,
) -> None:
    path = tmp_path / "input.json"
    path.write_bytes(content)
    monkeypatch.chdir(tmp_path)
    assert _run(monkeypatch, *command, str(path)) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: ") and err.count("\n") == 1


def test_learn_json_lists_every_sessions_assignment(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    assert _run(monkeypatch, "learn", "--visits", "3", "--json") == 0
    data = json.loads(capsys.readouterr().out)
    for robot in ("robot1", "robot2"):
        sessions = data[robot]["sessions"]
        assert len(sessions) == 15 and {"concept", "region", "place"} <= set(sessions[0])
        names = {p["name"] for p in data[robot]["places"]}
        assert {s["place"] for s in sessions} - {None} <= names


def test_bench_learning_scores_a_log_against_its_truth(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from onsite.spatial_concepts import synthetic

    obs, truth = synthetic.shared_names_home(0, sessions=40)
    log, labels = tmp_path / "log.jsonl", tmp_path / "truth.json"
    write_observations(obs, log)
    labels.write_text(truth.model_dump_json())
    png = tmp_path / "regions.png"
    args = ["bench", "learning", "--observations", str(log), "--truth", str(labels),
            "--seeds", "2", "--json", "--plot", str(png)]
    assert _run(monkeypatch, *args) == 0
    data = json.loads(capsys.readouterr().out)
    assert data["seeds"] == [0, 1] and len(data["runs"]) == 2
    assert 0.0 <= data["summary"]["concept_ari"] <= 1.0 and data["summary"]["true_places"] == 5
    assert png.read_bytes()[:4] == b"\x89PNG"
    labels.write_text('{"sessions": []}')
    assert _run(monkeypatch, *args) == 2
    err = capsys.readouterr().err
    assert err.startswith("error: the truth has 0 sessions") and err.count("\n") == 1


def test_learn_says_which_words_it_took_as_place_names(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, capsys: pytest.CaptureFixture[str]
) -> None:
    from onsite.spatial_concepts import synthetic

    obs, _ = synthetic.teaching_home(1, sessions=60)
    log = tmp_path / "said.jsonl"
    write_observations(obs, log)
    assert '"utterance"' in log.read_text(encoding="utf-8")
    assert _run(monkeypatch, "learn", "--observations", str(log), "--robot", "hsr",
                "--out", str(tmp_path / "k")) == 0
    said = capsys.readouterr().err
    line = " ".join(said.split())
    assert "place names" in line and "kitchen" in line and "galley" in line
    assert not re.search(r"\b(this|is|the|here)\b \(", line)


@pytest.mark.parametrize("args", [["learn", "--visits", "10000"],
                                  ["knowledge", "show", "--knowledge", "learned:10000"]])
def test_more_visits_than_a_robot_learns_from_is_one_line(capsys: pytest.CaptureFixture[str],
                                                          args: list[str]) -> None:
    from helpers import cli_one_line_error

    line = cli_one_line_error(capsys, *args)
    assert "make 50,000 sessions; a robot learns from at most 30,000: use at most 6,000 visits" in line
