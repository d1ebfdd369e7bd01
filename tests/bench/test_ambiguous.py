"""The everyday-request benchmark: request files, scoring, figures, the command and its files."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from helpers import onsite
from onsite.bench.ambiguous import (
    AmbiguousTask,
    check_tasks,
    default_task_files,
    part_name,
    read_ambiguous,
    run_ambiguous,
    score_request,
    summarize,
)
from onsite.errors import UsageError
from onsite.knowledge import KnowledgeSet
from onsite.language import ScriptedModel
from onsite.language.types import Message
from onsite.planning.decompose.lexicon import Lexicon
from onsite.scenario import Scenario, load_scenario


def task(id: str, instruction: str, acceptable: list[str]) -> AmbiguousTask:
    return AmbiguousTask(id=id, scenario="paper_house", instruction=instruction,
                         acceptable=acceptable)


def write(tmp_path: Path, lines: list[str], name: str = "ambiguous_x.jsonl") -> Path:
    path = tmp_path / name
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def test_the_request_files_are_valid_and_big_enough(house: Scenario, arena: Scenario) -> None:
    files = default_task_files()
    assert [part_name(f) for f in files] == ["dev", "heldout", "heldout2", "heldout3", "heldout4"]
    parts = [read_ambiguous(f) for f in files]
    homes = {"paper_house": house, "robocup_arena": arena,
             "shared_floor_home": load_scenario("shared_floor_home")}
    for f, tasks in zip(files, parts, strict=True):
        check_tasks(tasks, homes, str(f))
        for t in tasks:  # everyday wording: no request names a known object
            assert not Lexicon(homes[t.scenario].site.labels).find(t.instruction), t.id
    assert sum(1 for tasks in parts for t in tasks if t.acceptable) >= 60
    ids = [t.id for tasks in parts for t in tasks]
    assert len(ids) == len(set(ids))


@pytest.mark.parametrize(("lines", "problem"), [
    (['{"id": "a", "scenario": "paper_house", "instruction": "x", "acceptable": []}', "{"],
     ":2: not valid JSON"),
    (['{"id": "a", "scenario": "paper_house", "instruction": "x"}'], ":1: acceptable: Field required"),
    (['{"id": "a", "scenario": "s", "instruction": "x", "acceptable": []}'] * 2, "duplicate id"),
    ([""], "no requests"),
])
def test_a_bad_request_file_is_one_line_naming_the_place(tmp_path: Path, lines: list[str],
                                                         problem: str) -> None:
    with pytest.raises(UsageError, match=problem):
        read_ambiguous(write(tmp_path, lines))


def test_unknown_objects_or_scenarios_are_refused(house: Scenario) -> None:
    with pytest.raises(UsageError, match=r"unknown object.*unicorn"):
        check_tasks([task("a", "x", ["unicorn"])], {"paper_house": house}, "f")
    bad = AmbiguousTask(id="b", scenario="mars", instruction="x", acceptable=[])
    with pytest.raises(UsageError, match="scenario 'mars'"):
        check_tasks([bad], {"paper_house": house}, "f")


def test_scoring_of_one_request(house: Scenario) -> None:
    t = task("a", "My throat is dry.", ["fruits_juice", "cup"])
    good = score_request(t, "dev", "p", ["fruits_juice", "cup"],
                         {"fruits_juice": "robot1", "cup": "robot1"}, house)
    assert good.acceptable_set and good.true_positives == 2 and good.allocated_right == 1
    mixed = score_request(t, "dev", "p", ["cup", "muscat"], {"cup": "robot2"}, house)
    assert not mixed.acceptable_set and mixed.true_positives == 1 and mixed.allocated_right == 1
    assert not score_request(t, "dev", "p", [], {}, house).acceptable_set
    unknown = task("u", "Find a unicorn.", [])
    assert score_request(unknown, "dev", "p", [], {}, house).acceptable_set
    assert not score_request(unknown, "dev", "p", ["pig_doll"], {}, house).acceptable_set


def test_run_and_summary_with_a_scripted_model(house: Scenario, tables: KnowledgeSet) -> None:
    def scores(messages: list[Message], options: list[str]) -> list[float]:
        said = messages[0]["content"]
        wanted = "tooth paste" if "teeth" in said else "pudding box" if "sweet" in said else "-"
        return [4.0 if o.strip() == wanted else 0.0 for o in options]

    tasks = [task("t", "I need to clean my teeth before bed.", ["tooth_paste", "cup"]),
             task("s", "Something sweet, please.", ["apple"]),
             task("u", "Bring me my laptop.", [])]
    model = ScriptedModel(scores=scores)
    out = run_ambiguous({"dev": tasks}, ["grounded"], {"paper_house": (house, tables)},
                        model=model)
    assert next(s.inferred for s in out)[0] == "tooth_paste" and out[2].inferred == []
    figures = summarize(out)["dev"]["grounded"]
    assert figures["requests"] == 2 and figures["unknown_requests"] == 1
    assert figures["unknown_rejected"] == 1.0
    assert figures["acceptable_rate"] == 0.5 and figures["allocation"] == 1.0
    assert figures["llm_calls"] > 0 and figures["seconds"] >= 0
    spans = figures["intervals"]  # 1 of 2 acceptable: a wide Wilson interval around 0.5
    assert spans["acceptable_rate"][0] < 0.5 < spans["acceptable_rate"][1] < 1.0
    assert spans["unknown_rejected"][1] == 1.0 and spans["unknown_rejected"][0] < 0.5
    assert spans["recall"][0] >= 0.0 and spans["recall"][1] <= 1.0


def test_the_plot_has_a_panel_per_part_three_to_a_row(tmp_path: Path) -> None:
    from PIL import Image

    from onsite.bench.ambiguous_plot import plot_ambiguous

    figures = {"requests": 10, "unknown_requests": 2, "acceptable_rate": 0.8, "precision": 0.9,
               "recall": 0.5, "allocation": 1.0, "unknown_rejected": 1.0,
               "intervals": {"acceptable_rate": [0.49, 0.94], "recall": [0.3, 0.7]}}
    sizes = []
    for parts in (1, 3, 5):
        png = plot_ambiguous({f"p{i}": {"grounded": figures} for i in range(parts)},
                             tmp_path / f"{parts}.png")
        sizes.append(Image.open(png).size)
    assert sizes[0][0] < sizes[1][0] == sizes[2][0] and sizes[1][1] < sizes[2][1]


def test_the_command_writes_json_and_a_plot_against_a_server(tmp_path: Path) -> None:
    from language.lm_fakes import Canned, FakeServer, chat_body

    reply = json.dumps({"subtasks": [{"object": "tooth_paste", "reason": "teeth"}]})
    server = FakeServer([Canned(body=chat_body(reply)) for _ in range(4)])
    lines = [json.dumps({"id": "a", "scenario": "paper_house", "acceptable": ["tooth_paste"],
                         "instruction": "I need to clean my teeth before bed."}),
             json.dumps({"id": "b", "scenario": "paper_house", "acceptable": [],
                         "instruction": "Bring me my laptop."})]
    path, out, png = write(tmp_path, lines, "ambiguous_mine.jsonl"), tmp_path / "a.json", \
        tmp_path / "a.png"
    try:
        p = onsite("bench", "ambiguous", "--tasks", str(path), "--model", "openai:fake",
                   "--base-url", server.url, "--no-cache", "--knowledge", "paper_tables",
                   "--out", str(out), "--plot", str(png))
    finally:
        server.close()
    assert p.returncode == 0, p.stderr
    assert "part mine" in p.stdout and "100%" in p.stdout
    data = json.loads(out.read_text())
    assert data["config"]["model"] == "openai:fake" and data["config"]["seed"] == 0
    assert data["summary"]["mine"]["grounded"]["acceptable_rate"] == 1.0
    assert [r["inferred"] for r in data["requests"]] == [["tooth_paste"], []]
    assert len(server.requests) == 1 and png.read_bytes()[:4] == b"\x89PNG"


def test_the_command_refuses_a_scenario_no_request_names(tmp_path: Path) -> None:
    lines = [json.dumps({"id": "a", "scenario": "paper_house", "acceptable": [],
                         "instruction": "x"})]
    p = onsite("bench", "ambiguous", "--tasks", str(write(tmp_path, lines)),
               "--scenario", "robocup_arena", "--model", "scripted")
    assert p.returncode == 2 and p.stderr.count("\n") == 1 and "no request is for" in p.stderr
