"""`onsite bench` as a user runs it: real processes, files written, one-line errors."""

from __future__ import annotations

import json
import signal
import subprocess
import sys
import time
from pathlib import Path


def onsite(*args: str) -> subprocess.CompletedProcess[str]:
    return subprocess.run([sys.executable, "-m", "onsite", *args], capture_output=True, text=True,
                          timeout=120)


def test_tasks_then_exp1_from_the_file(tmp_path: Path) -> None:
    tasks, out, png = tmp_path / "tasks.jsonl", tmp_path / "exp1.json", tmp_path / "exp1.png"
    p = onsite("bench", "tasks", "--out", str(tasks), "--seed", "3")
    assert p.returncode == 0, p.stderr
    assert len(tasks.read_text().splitlines()) == 50
    p = onsite("bench", "exp1", "--planners", "grounded,random", "--knowledge", "paper_tables",
               "--tasks", str(tasks), "--repeats", "2", "--out", str(out), "--plot", str(png))
    assert p.returncode == 0, p.stderr
    assert "Reported in the paper (GPT-4" in p.stdout and "47/50" in p.stdout
    assert "50.0 ± 0.0 /50" in p.stdout
    data = json.loads(out.read_text())
    assert set(data) == {"config", "summary", "tasks"}
    assert data["config"]["seeds"] == [0, 1] and data["config"]["tasks"] == str(tasks)
    assert data["summary"]["grounded"]["total"] == [100, 100]
    assert png.read_bytes()[:4] == b"\x89PNG"


def test_exp2_with_the_fault_reports_the_halted_robot() -> None:
    p = onsite("bench", "exp2", "--planner", "grounded", "--fault", "robot1:halt-after-pick",
               "--instruction", "bring the bag, the snacks, the water bottle and the fruit juice")
    assert p.returncode == 0, p.stderr
    assert "robot2 action sequence" in p.stdout and "(halted)" in p.stdout
    assert "halted ['robot1']" in p.stdout and "undelivered" in p.stdout and "Makespan" in p.stdout


def test_json_prints_the_record_on_stdout_and_out_writes_it(tmp_path: Path) -> None:
    out = tmp_path / "eff.json"
    p = onsite("bench", "efficiency", "--planner", "grounded", "--knowledge", "paper_tables", "--json",
               "--out", str(out))
    assert p.returncode == 0, p.stderr
    printed = json.loads(p.stdout)
    assert printed == json.loads(out.read_text())
    assert printed["config"]["planners"] == ["grounded"] and "Executed in the simulator" not in p.stdout


def test_misuse_is_one_line_and_exit_2(tmp_path: Path) -> None:
    bad = tmp_path / "bad.jsonl"
    good = '{"id": "a", "type": "random", "instruction": "find apple", "objects": ["apple"]}'
    bad.write_text(good + "\n{oops\n")
    for args, words in [(["exp1", "--tasks", str(bad)], f"{bad}:2"),
                        (["exp1", "--planners", "grounded,clever"], "clever"),
                        (["exp2", "--fault", "robot1:explode"], "bad fault")]:
        p = onsite("bench", *args)
        lines = [ln for ln in p.stderr.splitlines() if ln.strip()]
        assert p.returncode == 2 and len(lines) == 1 and words in lines[0], (args, p.stderr)


def test_exp1_by_default_compares_the_planners_that_need_no_model(tmp_path: Path) -> None:
    out = tmp_path / "exp1.json"
    p = onsite("bench", "exp1", "--knowledge", "paper_tables", "--json", "--out", str(out))
    assert p.returncode == 0, p.stderr
    data = json.loads(p.stdout)
    assert data["config"]["planners"] == ["grounded", "random", "optimal"]
    assert data["config"]["model"] is None and "interrupted" not in data["config"]
    assert json.loads(out.read_text()) == data and not (tmp_path / "exp1.json.part").exists()


def test_exp1_stopped_with_ctrl_c_keeps_what_it_finished(tmp_path: Path) -> None:
    out, part = tmp_path / "exp1.json", tmp_path / "exp1.json.part"
    proc = subprocess.Popen([sys.executable, "-m", "onsite", "bench", "exp1", "--planners", "grounded",
                             "--knowledge", "paper_tables", "--repeats", "1000", "--out", str(out)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + 120
        while not (part.exists() and part.read_text().count("\n") >= 5):
            assert proc.poll() is None and time.monotonic() < deadline, proc.communicate()
            time.sleep(0.1)
        proc.send_signal(signal.SIGINT)
        stdout, stderr = proc.communicate(timeout=60)
    finally:
        proc.kill()
    assert proc.returncode == 130, stderr
    data = json.loads(out.read_text())
    done = data["summary"]["grounded"]["total"][1]
    assert data["config"]["interrupted"] is True and 5 <= done < 50_000
    assert len(data["tasks"]) == done and "interrupted: reported the" in stderr
    assert "Allocation success" in stdout and not part.exists()
