"""--record and --html on onsite run, and onsite view, as a user runs them."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
from pathlib import Path

import pytest

from helpers import onsite
from onsite.cli import main
from viz.mcap_read import read_mcap
from viz.ws_client import Subscribed, advertised, connect, free_port


def test_run_writes_both_and_view_rebuilds_them_from_the_json(tmp_path: Path) -> None:
    mcap, html = tmp_path / "run.mcap", tmp_path / "out" / "run.html"
    p = onsite("run", "find the banana", "--knowledge", "paper_tables", "--planner", "grounded",
               "--json", "--record", str(mcap), "--html", str(html), "--record-object", "cup")
    assert p.returncode == 0, p.stderr
    run = json.loads(p.stdout)
    assert f"wrote {mcap}" in p.stderr and f"wrote {html}" in p.stderr
    messages, counts = read_mcap(mcap)
    steps = sum(len(r["steps"]) for r in run["robots"].values())
    assert len([m for m in messages if m.topic == "/log" and " step " in m.message.message]) == steps
    assert "cup" in html.read_text()
    saved = tmp_path / "run.json"
    saved.write_text(p.stdout)
    again = tmp_path / "again.mcap"
    v = onsite("view", str(saved), "--html", str(tmp_path / "v.html"), "--record", str(again),
               "--record-object", "cup")
    assert v.returncode == 0, v.stderr
    assert read_mcap(again)[1] == counts  # the same recording from the saved run
    assert (tmp_path / "v.html").read_text() == html.read_text()


def _main(args: list[str], monkeypatch: pytest.MonkeyPatch,
          capsys: pytest.CaptureFixture[str]) -> tuple[int, str]:
    """The command line in this process (faster than a new one for many small cases)."""
    monkeypatch.setattr(sys, "argv", ["onsite", *args])
    with pytest.raises(SystemExit) as done:
        main()
    return int(done.value.code or 0), capsys.readouterr().err


def test_bad_input_exits_2_with_one_line(tmp_path: Path, monkeypatch: pytest.MonkeyPatch,
                                         capsys: pytest.CaptureFixture[str]) -> None:
    not_a_run = tmp_path / "x.json"
    not_a_run.write_text('{"instruction": "hi"}')
    page = str(tmp_path / "a.html")
    cases = [
        ["view", str(tmp_path / "missing.json"), "--html", page],
        ["view", str(not_a_run), "--html", page],
        ["view", str(not_a_run)],
        ["run", "find the banana", "--knowledge", "paper_tables", "--planner", "grounded",
         "--record-object", "unicorn", "--html", page],
        ["run", "find the banana", "--knowledge", "paper_tables", "--foxglove-port", "9000"],
        ["view", str(not_a_run), "--foxglove-wait", "5"],
    ]
    for args in cases:
        code, err = _main(args, monkeypatch, capsys)
        lines = [ln for ln in err.splitlines() if ln.strip()]
        assert code == 2 and len(lines) == 1 and lines[0].startswith("error: "), (args, err)
    assert not (tmp_path / "a.html").exists()


def test_run_with_foxglove_serves_the_simulated_run_on_loopback() -> None:
    port = free_port()
    proc = subprocess.Popen([sys.executable, "-m", "onsite", "run", "find the banana", "--knowledge",
                             "paper_tables", "--planner", "grounded", "--json", "--foxglove",
                             "--foxglove-port", str(port), "--foxglove-wait", "60"],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        ws = connect(port)
        client = Subscribed(ws, advertised(ws, 9))
        first = None
        while first is None:
            first = client.next()
        ws.close()
        proc.send_signal(signal.SIGINT)
        out, err = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 0 and "stopped" in err, err
    assert first.topic == "/run" and first.message["instruction"] == json.loads(out)["instruction"]
    assert {c["topic"] for c in client.channels.values()} >= {"/tf", "/log", "/knowledge/robot2"}
