"""Experiment 1 end to end in the library: planners by name, JSON layout, repeats, model usage."""

from __future__ import annotations

import json
from pathlib import Path

from onsite.bench.exp1 import run_exp1
from onsite.bench.planners import parse_planners, registered_planners
from onsite.bench.plot import plot_exp1
from onsite.bench.tables import exp1_rows, paper_rows
from onsite.bench.taskio import read_tasks
from onsite.knowledge import KnowledgeSet
from onsite.language import Message, ScriptedModel
from onsite.planning.planners.registry import PLANNERS
from onsite.scenario import Scenario

SUMMARY_KEYS = {"by_type", "total", "subtask_accuracy", "decomposition_exact", "llm_calls_per_task",
                "prompt_tokens_per_task", "seconds_per_task"}


def test_grounded_beats_random_on_the_paper_tables(house: Scenario, tables: KnowledgeSet) -> None:
    report = run_exp1(house, tables, ["grounded", "random"], [0])
    grounded, rnd = report.summary["grounded"], report.summary["random"]
    assert grounded["by_type"] == {"random": [20, 20], "hard": [10, 10], "commonsense": [10, 10],
                                   "mixed": [10, 10]}
    assert grounded["total"] == [50, 50] and grounded["subtask_accuracy"] == 1.0
    assert 0 < rnd["total"][0] < 50 and rnd["decomposition_exact"] == 1.0
    assert rnd["subtask_accuracy"] < 1.0


def test_json_layout(house: Scenario, tables: KnowledgeSet) -> None:
    report = run_exp1(house, tables, ["grounded", "random"], [4], config={"knowledge": "paper_tables"})
    data = json.loads(report.model_dump_json())
    assert set(data) == {"config", "summary", "tasks"}
    assert {"planners", "model", "knowledge", "scenario", "seeds"} <= set(data["config"])
    assert data["config"]["seeds"] == [4] and data["config"]["knowledge"] == "paper_tables"
    assert all(set(s) >= SUMMARY_KEYS for s in data["summary"].values())
    assert len(data["tasks"]) == 50
    result = data["tasks"][0]["results"]["random"]
    assert {"subtasks", "allocation", "success"} <= set(result)
    assert data["tasks"][0]["instruction"]


def test_repeats_give_confidence_intervals(house: Scenario, tables: KnowledgeSet) -> None:
    report = run_exp1(house, tables, ["random"], [0, 1, 2])
    s = report.summary["random"]
    assert s["total"][1] == 150 and s["repeats"] == 3
    mean, half = s["ci95"]["total"]
    assert mean == round(s["total"][0] / 3, 4) and half is not None and half >= 0
    assert "±" in exp1_rows(report.summary)[1][0][-1]


def test_a_model_planner_plugs_in_by_name(house: Scenario, tables: KnowledgeSet) -> None:
    def reply(messages: list[Message]) -> str:
        ids = [f"s{i}" for i in (1, 2) if f"s{i}" in messages[-1]["content"]]
        return json.dumps({"assignments": [{"subtask": s, "robot": "robot1"} for s in ids]})

    model = ScriptedModel(reply)
    report = run_exp1(house, tables, ["commonsense"], [0], model=model)
    s = report.summary["commonsense"]
    assert report.config["model"] == "scripted"
    assert s["llm_calls_per_task"] >= 1 and s["prompt_tokens_per_task"] > 0
    assert s["by_type"]["random"][0] < 20  # everything to robot1: the 2F half fails


def test_default_planners_are_the_registered_ones() -> None:
    assert parse_planners(None) == registered_planners() == list(PLANNERS)
    assert parse_planners("random, grounded,random") == ["random", "grounded"]


def test_the_paper_is_printed_apart(tmp_path: Path, house: Scenario, tables: KnowledgeSet) -> None:
    _headers, rows = paper_rows()
    assert rows[0] == ["Proposed Method", "17/20", "10/10", "10/10", "10/10", "47/50"]
    assert [r[-1] for r in rows] == ["47/50", "28/50", "26/50"]
    report = run_exp1(house, tables, ["grounded", "random"], [0, 1])
    png = plot_exp1(report.summary, tmp_path / "exp1.png")
    assert png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_a_task_set_of_its_own_types_gets_its_own_columns_after_the_papers(
        tmp_path: Path, house: Scenario, tables: KnowledgeSet) -> None:
    lines = [("k1", "kitchen things", "find the apple", ["apple"]),
             ("h1", "hard", "find the banana", ["banana"]),
             ("b1", "bathroom", "find the body sponge", ["body_sponge"]),
             ("k2", "kitchen things", "find the apple and the banana", ["apple", "banana"]),
             ("r1", "random", "find the apple", ["apple"])]
    path = tmp_path / "mine.jsonl"
    path.write_text("".join(json.dumps({"id": i, "type": t, "instruction": text, "objects": o}) + "\n"
                            for i, t, text, o in lines))
    report = run_exp1(house, tables, ["grounded"], [0], tasks=read_tasks(path, house))
    by_type = report.summary["grounded"]["by_type"]
    assert list(by_type) == ["random", "hard", "kitchen things", "bathroom"]
    assert by_type["kitchen things"][1] == 2 and by_type["bathroom"][1] == 1
    headers, rows = exp1_rows(report.summary)
    assert headers == ["planner (ours)", "Random", "Hard-to-Predict", "kitchen things", "bathroom", "Total"]
    assert rows[0][-1] == f"{report.summary['grounded']['total'][0]}/5"
    assert plot_exp1(report.summary, tmp_path / "mine.png").read_bytes()[:4] == b"\x89PNG"


def test_an_interrupted_run_reports_what_it_finished(
        tmp_path: Path, house: Scenario, tables: KnowledgeSet) -> None:
    journal = tmp_path / "exp1.json.part"
    done = []

    def stop_after_three(finished: int, total: int) -> None:
        done.append(finished)
        if finished == 3:
            raise KeyboardInterrupt

    report = run_exp1(house, tables, ["grounded", "random"], [0], progress=stop_after_three,
                      journal=journal)
    assert report.config["interrupted"] is True and done == [1, 2, 3]
    assert sum(s["total"][1] for s in report.summary.values()) == 3
    kept = [json.loads(line) for line in journal.read_text().splitlines()]
    assert [(k["id"], k["planner"]) for k in kept] == [
        (t["id"], p) for t in report.tasks for p in t["results"]]
    full = run_exp1(house, tables, ["grounded", "random"], [0])
    assert "interrupted" not in full.config
    for part, whole in zip(report.tasks, full.tasks, strict=False):
        for p, result in part["results"].items():
            assert result["allocation"] == whole["results"][p]["allocation"]
