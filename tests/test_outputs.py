"""Every file the command line writes is written whole (or not at all) and never through a link."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from helpers import cli_one_line_error
from onsite import files
from onsite.errors import UsageError
from onsite.files import atomic_output, open_append, write_atomic
from onsite.fleet.run.journal import Journal
from onsite.knowledge import save_knowledge
from onsite.knowledge_sets import paper_tables
from onsite.pipeline import run_simulated
from onsite.planning.planners.registry import make_planner
from onsite.scenario import load_scenario

LINKED = "is a symbolic link: give the file itself"


@pytest.fixture(scope="module")
def run_json(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """A run saved as ``onsite run --json`` prints it."""
    run = run_simulated("find the banana", load_scenario("paper_house"), paper_tables(),
                        make_planner("grounded"), knowledge_name="paper_tables")
    path = tmp_path_factory.mktemp("run") / "run.json"
    path.write_text(run.model_dump_json())
    return path


def _link(tmp_path: Path, name: str) -> tuple[Path, Path]:
    """A symbolic link ``name`` to a file holding ``keep``."""
    target = tmp_path / "target.txt"
    target.write_text("keep")
    link = tmp_path / name
    link.symlink_to(target)
    return link, target


@pytest.mark.parametrize("flag", ["--html", "--record"])
def test_view_refuses_to_write_through_a_symbolic_link(
        run_json: Path, tmp_path: Path, capsys: pytest.CaptureFixture[str], flag: str) -> None:
    link, target = _link(tmp_path, "out")
    line = cli_one_line_error(capsys, "view", str(run_json), flag, str(link))
    assert line.endswith(f"{link} {LINKED}"), line
    assert target.read_text() == "keep" and link.is_symlink()


def test_run_refuses_a_linked_output_before_it_runs(tmp_path: Path,
                                                    capsys: pytest.CaptureFixture[str]) -> None:
    from onsite.cli import run_cli

    link, target = _link(tmp_path, "run.mcap")
    code = run_cli(["run", "find the banana", "--knowledge", "paper_tables", "--planner", "grounded",
                    "--json", "--record", str(link)])
    out, err = capsys.readouterr()
    assert code == 2 and err.strip() == f"error: --record: {link} {LINKED}"
    assert out == "" and target.read_text() == "keep"  # refused before the run, not after it


def test_view_replaces_an_existing_page_whole(run_json: Path, tmp_path: Path,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    from onsite.cli import run_cli

    page = tmp_path / "run.html"
    page.write_text("old")
    assert run_cli(["view", str(run_json), "--html", str(page)]) == 0
    assert page.read_text().startswith("<!DOCTYPE html>") and os.listdir(tmp_path) == ["run.html"]


def test_an_error_mid_write_leaves_the_old_file_and_no_temporary_one(tmp_path: Path) -> None:
    path = tmp_path / "state.json"
    write_atomic(path, "old")
    with pytest.raises(RuntimeError, match="mid-write"), atomic_output(path) as out:
        out.write(b"half of the new")
        raise RuntimeError("mid-write")
    assert path.read_text() == "old" and os.listdir(tmp_path) == ["state.json"]


def test_a_full_disk_mid_write_is_one_line_and_leaves_the_old_file(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    path = tmp_path / "k.json"
    write_atomic(path, "old")

    def full(fd: int) -> None:
        raise OSError(28, "No space left on device")

    monkeypatch.setattr(os, "fsync", full)
    with pytest.raises(UsageError, match=r"^cannot write the knowledge to .* \(No space left"):
        write_atomic(path, "new", "knowledge")
    assert path.read_text() == "old" and os.listdir(tmp_path) == ["k.json"]


def test_library_writers_refuse_links_too(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    from onsite.fleet.manage.state_file import FleetState, save_state

    knowledge = tmp_path / "knowledge"
    knowledge.mkdir()
    target = tmp_path / "elsewhere.json"
    target.write_text("keep")
    (knowledge / "robot1.json").symlink_to(target)
    with pytest.raises(UsageError, match=LINKED):
        save_knowledge({"robot1": paper_tables()["robot1"]}, knowledge)
    monkeypatch.setenv("ONSITE_CACHE_DIR", str(tmp_path / "cache"))
    (tmp_path / "cache" / "fleet").mkdir(parents=True)
    (tmp_path / "cache" / "fleet" / "f.json").symlink_to(target)
    with pytest.raises(UsageError, match=LINKED):
        save_state(FleetState(fleet="f", endpoint="tcp/127.0.0.1:1", scenario="s", processes=[]))
    assert target.read_text() == "keep"


def test_appends_refuse_a_link_even_one_made_after_the_check(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    link, target = _link(tmp_path, "run.jsonl")
    with pytest.raises(UsageError, match=LINKED):
        Journal(link)
    monkeypatch.setattr(files, "refuse_link", lambda path, param=None: None)  # the race: O_NOFOLLOW
    with pytest.raises(UsageError, match=LINKED):
        open_append(link)
    assert target.read_text() == "keep"
    log = tmp_path / "log.jsonl"
    for line in ("a\n", "b\n"):
        with open_append(log) as out:
            out.write(line)
    assert log.read_text() == "a\nb\n"


def test_a_device_is_written_in_place(tmp_path: Path) -> None:
    if not Path("/dev/null").exists():
        pytest.skip("no /dev/null here")
    write_atomic(Path("/dev/null"), b"gone")
    assert Path("/dev/null").exists() and not Path("/dev/null").is_file()


@pytest.mark.parametrize("command", [["bench", "tasks"], ["scenarios", "generate", "--rooms", "4",
                                                           "--robots", "1", "--objects", "2"]])
def test_out_files_refuse_a_symbolic_link(tmp_path: Path, capsys: pytest.CaptureFixture[str],
                                          command: list[str]) -> None:
    link, target = _link(tmp_path, "out.txt")
    line = cli_one_line_error(capsys, *command, "--out", str(link))
    assert line == f"error: --out: {link} {LINKED}"
    assert target.read_text() == "keep" and link.is_symlink()


def test_bench_tasks_replaces_its_out_file_whole(tmp_path: Path) -> None:
    from onsite.cli import run_cli

    out = tmp_path / "tasks.jsonl"
    out.write_text("old")
    assert run_cli(["bench", "tasks", "--out", str(out)]) == 0
    assert out.read_text().startswith('{"id"') and os.listdir(tmp_path) == ["tasks.jsonl"]


def test_recorded_observations_are_not_appended_through_a_link(
        tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    target = tmp_path / "target.jsonl"
    target.write_text("keep\n")
    for robot in ("robot1", "robot2"):  # paper_house's robots: whichever moves meets a link
        (tmp_path / f"obs.{robot}.jsonl").symlink_to(target)
    from onsite.cli import run_cli

    code = run_cli(["run", "find the banana", "--knowledge", "paper_tables", "--planner",
                    "grounded", "--json", "--record-observations", str(tmp_path / "obs.jsonl")])
    out, err = capsys.readouterr()
    assert code == 2 and out == ""  # refused before the run: no result printed
    assert err.startswith("error: --record-observations: ") and err.strip().endswith(LINKED), err
    assert target.read_text() == "keep\n"


def test_a_transcript_is_not_written_through_a_link(tmp_path: Path) -> None:
    from onsite.language.transcript import Transcript, read_transcript

    link, target = _link(tmp_path, "calls.jsonl")
    with pytest.raises(UsageError, match=LINKED) as caught:
        Transcript(link).write({"request": "hello"})
    assert caught.value.param == "transcript" and target.read_text() == "keep"
    path = tmp_path / "t" / "calls.jsonl"
    Transcript(path).write({"request": "ab\udcff"})  # an undecodable byte is written as ?
    Transcript(path).write({"request": "again"})
    assert [r["request"] for r in read_transcript(path)] == ["ab?", "again"]


def test_a_benchmark_journal_is_not_opened_through_a_link(tmp_path: Path) -> None:
    from onsite.bench.journal import run_kept

    link, target = _link(tmp_path, "exp1.json.part")
    with pytest.raises(UsageError, match=LINKED):
        run_kept(lambda keep: None, lambda done: None, link)
    assert target.read_text() == "keep"


def test_task_files_and_baseline_tables_refuse_links(tmp_path: Path) -> None:
    from onsite.bench.taskio import write_tasks
    from onsite.language.baseline_tables import write_table

    link, target = _link(tmp_path, "tasks.jsonl")
    with pytest.raises(UsageError, match=LINKED):
        write_tasks([], link)
    (tmp_path / "table.json").symlink_to(target)
    with pytest.raises(UsageError, match=LINKED):
        write_table(tmp_path, "table.json", "k", {}, {" cup": (-3.0, 0.5)})
    assert target.read_text() == "keep"


def test_keys_are_private_and_never_written_through_a_link(tmp_path: Path) -> None:
    from onsite.fleet.security.keys import Pem, save_pem

    folder = tmp_path / "keys"
    folder.mkdir()
    old = folder / "robot-r1.key"
    old.write_bytes(b"old")
    old.chmod(0o644)
    save_pem(folder, "robot-r1", Pem(cert=b"CERT", key=b"KEY"))
    assert old.read_bytes() == b"KEY" and old.stat().st_mode & 0o777 == 0o600
    assert (folder / "robot-r1.crt").read_bytes() == b"CERT"
    target = tmp_path / "target.txt"
    target.write_text("keep")
    (folder / "coordinator.key").symlink_to(target)
    with pytest.raises(UsageError, match=LINKED):
        save_pem(folder, "coordinator", Pem(cert=b"CERT", key=b"KEY"))
    assert target.read_text() == "keep" and sorted(os.listdir(folder)) == [
        "coordinator.crt", "coordinator.key", "robot-r1.crt", "robot-r1.key"]


def test_caches_skip_a_linked_entry_with_a_warning(tmp_path: Path,
                                                   caplog: pytest.LogCaptureFixture) -> None:
    from onsite.language.response_cache import ResponseCache
    from onsite.spatial_concepts.knowledge_cache import _store

    link, target = _link(tmp_path, "knowledge.json")
    _store(link, "key", {})
    cache = ResponseCache(tmp_path / "llm")
    (tmp_path / "llm" / "ab").mkdir(parents=True)
    (tmp_path / "llm" / "ab" / "abcd.json").symlink_to(target)
    cache.put("abcd", {"text": "hi"})
    cache.put("cdef", {"text": "kept"})  # the cache stays on for other entries
    assert target.read_text() == "keep" and cache.get("cdef") == {"text": "kept"}
    warned = [r.getMessage() for r in caplog.records if r.levelname == "WARNING"]
    assert len(warned) == 2 and all(LINKED in w for w in warned), warned


def test_a_read_only_response_cache_turns_itself_off_once(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch, caplog: pytest.LogCaptureFixture) -> None:
    from onsite.language.response_cache import ResponseCache

    def refused(*args: object, **kwargs: object) -> int:
        raise PermissionError(13, "Permission denied")

    cache = ResponseCache(tmp_path / "llm")
    assert cache.folder is not None
    monkeypatch.setattr(os, "open", refused)  # every file the cache would make
    cache.put("abcd", {"text": "hi"})
    cache.put("cdef", {"text": "hi"})
    warned = [r.getMessage() for r in caplog.records if r.levelname == "WARNING"]
    assert cache.folder is None and len(warned) == 1 and "response cache is off" in warned[0]


def test_benchmark_figures_refuse_a_link_and_are_written_whole(tmp_path: Path) -> None:
    pytest.importorskip("matplotlib")
    from onsite.bench.ambiguous_plot import plot_ambiguous

    summary = {"p": {"grounded": {"requests": 4, "unknown_requests": 0, "acceptable_rate": 0.5,
                                  "precision": 1.0, "recall": 0.5, "allocation": 1.0,
                                  "unknown_rejected": 1.0, "intervals": {}}}}
    link, target = _link(tmp_path, "fig.png")
    with pytest.raises(UsageError, match=LINKED) as caught:
        plot_ambiguous(summary, link)
    assert caught.value.param == "plot" and target.read_text() == "keep"
    png = tmp_path / "new.png"
    png.write_text("old")
    assert plot_ambiguous(summary, png).read_bytes()[:4] == b"\x89PNG"
    assert sorted(os.listdir(tmp_path)) == ["fig.png", "new.png", "target.txt"]
