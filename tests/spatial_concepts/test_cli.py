"""`onsite learn` and `onsite knowledge plot` through the real entry point."""

from __future__ import annotations

import json
import sys
from pathlib import Path

import pytest

from onsite.cli import main
from onsite.scenario import Scenario
from onsite.spatial_concepts import generate_sessions, write_observations


def _run(monkeypatch: pytest.MonkeyPatch, *args: str) -> int:
    monkeypatch.setattr(sys, "argv", ["onsite", *args])
    try:
        main()
    except SystemExit as exit_:
        return int(exit_.code or 0)
    return 0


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
    assert err == [f"error: {log}:2: missing field 'y'; every line needs a position x, y in metres"]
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
