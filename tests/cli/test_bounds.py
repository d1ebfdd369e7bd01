"""Every input bounded: numeric options, task lines, scenario ids, and text bound for a terminal."""

from __future__ import annotations

from pathlib import Path

import pytest

from helpers import cli_one_line_error, tiny_scenario_dict, write_scenario
from onsite.cli.output import shown
from onsite.errors import UsageError

NUMBERS = ["inf", "-inf", "nan", "1e12", "-1"]
OPTIONS = [
    (["run", "find the banana", "--fleet"], "--wait-timeout"),
    (["run", "find the banana", "--foxglove"], "--foxglove-wait"),
    (["robot", "serve", "--robot", "robot1"], "--time-scale"),
    (["robot", "serve", "--robot", "robot1"], "--setup-timeout"),
    (["fleet", "up"], "--time-scale"),
    (["fleet", "up"], "--start-timeout"),
    (["bench", "fleet"], "--failure-rate"),
    (["bench", "learning", "--log", "office"], "--unit"),
]


@pytest.mark.parametrize("value", NUMBERS)
@pytest.mark.parametrize(("command", "flag"), OPTIONS)
def test_every_numeric_option_is_finite_and_in_range(capsys: pytest.CaptureFixture[str],
                                                     command: list[str], flag: str, value: str) -> None:
    line = cli_one_line_error(capsys, *command, f"{flag}={value}")
    assert f"Invalid value for '{flag}'" in line and "give a finite number" in line


@pytest.mark.parametrize("value", NUMBERS)
def test_a_model_timeout_is_finite_positive_and_at_most_a_day(capsys: pytest.CaptureFixture[str],
                                                              value: str) -> None:
    line = cli_one_line_error(capsys, "run", "find the banana", "--model", "scripted",
                              f"--timeout={value}")
    assert line.startswith("error: --timeout: a timeout must be a positive number of seconds up to 86400")


@pytest.mark.parametrize("flag", ["--time-scale", "--setup-timeout"])
def test_zero_is_refused_where_a_positive_number_is_needed(capsys: pytest.CaptureFixture[str],
                                                           flag: str) -> None:
    line = cli_one_line_error(capsys, "robot", "serve", "--robot", "robot1", f"{flag}=0")
    assert f"Invalid value for '{flag}'" in line


@pytest.mark.parametrize("seed", ["-1", str(2**32), "1e3"])
def test_seeds_are_integers_in_range(capsys: pytest.CaptureFixture[str], seed: str) -> None:
    assert "'--seed'" in cli_one_line_error(capsys, "run", "find the banana", "--seed", seed)


@pytest.mark.parametrize("seconds", [float("inf"), float("nan"), 1e12, 0.0])
def test_the_library_refuses_a_model_timeout_no_timer_can_hold(seconds: float) -> None:
    from onsite.language import make_model

    with pytest.raises(UsageError, match="a timeout must be a positive number of seconds") as err:
        make_model("scripted", timeout=seconds)
    assert err.value.param == "timeout"


@pytest.mark.parametrize("scale", [float("inf"), float("nan"), 0.0, 1e12])
def test_the_library_refuses_a_time_scale_out_of_range(scale: float) -> None:
    from onsite.fleet.robot.robot_process import RobotOptions, check_options
    from onsite.fleet.wire.session import Endpoints

    options = RobotOptions(robot="robot1", scenario="paper_house", endpoints=Endpoints(),
                           time_scale=scale)
    with pytest.raises(UsageError, match="the time scale must be a number") as err:
        check_options(options)
    assert err.value.param == "time_scale"


@pytest.mark.parametrize("depth", [40, 100_000])
def test_a_deeply_nested_request_line_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                  depth: int) -> None:
    acceptable = "[" * depth + "]" * depth
    path = tmp_path / "requests.jsonl"
    path.write_text('{"id": "a", "scenario": "paper_house", "instruction": "x", "acceptable": '
                    f"{acceptable}}}\n")
    line = cli_one_line_error(capsys, "bench", "ambiguous", "--tasks", str(path), "--model", "scripted")
    assert f"{path}:1: " in line and ("nested" in line)


@pytest.mark.parametrize(("part", "where"), [
    ("objects", "objects.0.id"), ("robots", "robots.0.id")])
def test_an_empty_object_or_robot_id_is_one_line(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                                 part: str, where: str) -> None:
    data = tiny_scenario_dict()
    data[part][0]["id"] = ""
    path = write_scenario(tmp_path, data)
    line = cli_one_line_error(capsys, "run", "bring the apple", "--scenario", str(path),
                              "--planner", "grounded")
    assert f"{where}: String should have at least 1 character" in line


ESCAPES = "\x1b[31mred\x1b]0;title\x07 \x9b2J [bold]b[/bold]\r\n"


def test_shown_text_holds_no_control_character_and_no_markup() -> None:
    from rich.console import Console

    console = Console(record=True, force_terminal=True, width=200)
    console.print(shown(ESCAPES))
    out = console.export_text()
    assert not any(ord(c) < 32 and c != "\n" for c in out) and "\x9b" not in out
    assert r"\x1b[31mred" in out and "[bold]b[/bold]" in out and r"\r\n" in out


def test_an_instruction_with_escape_sequences_prints_them_escaped(
        capsys: pytest.CaptureFixture[str]) -> None:
    from onsite.cli import run_cli

    assert run_cli(["run", f"find the banana {ESCAPES}", "--knowledge", "paper_tables",
                    "--planner", "grounded"]) == 0
    out = capsys.readouterr().out
    assert "\x1b" not in out and "\x07" not in out and "\x9b" not in out
    assert r"find the banana \x1b[31mred\x1b]0;title\x07" in out.replace("\n", "")


def test_a_bench_table_cell_is_escaped(capsys: pytest.CaptureFixture[str]) -> None:
    from onsite.cli.output import report

    report({"x": 1}, out=None, as_json=False, heading="h",
           tables=[((["planner", "n"], [["\x1b[2Jevil", "1"]]), "t")])
    out = capsys.readouterr().out
    assert "\x1b" not in out and r"\x1b[2Jevil" in out


def test_a_connection_error_is_not_called_an_output_failure(monkeypatch: pytest.MonkeyPatch,
                                                           capsys: pytest.CaptureFixture[str]) -> None:
    from onsite.cli import run_cli

    def refused(name: str) -> None:
        raise ConnectionRefusedError(111, "Connection refused")

    monkeypatch.setattr("onsite.scenario.load_scenario", refused)
    assert run_cli(["run", "find the banana"]) == 1
    assert capsys.readouterr().err.splitlines() == ["error: a connection failed (Connection refused)"]
