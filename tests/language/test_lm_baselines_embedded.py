"""The calibration baselines shipped for the embedded model: complete for the built-in homes,
equal to what the model computes, and extended for a new home by ``onsite calibrate``."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from typer.testing import CliRunner

from helpers import tiny_scenario_dict, write_scenario
from onsite.cli.app import app
from onsite.language import make_model
from onsite.language.base import ChatModel
from onsite.language.baseline_tables import prompts_fingerprint, shipped, spread_of
from onsite.planning.decompose.relevance import PHRASINGS, neutral_prompts, uncalibrated
from onsite.scenario import builtin_scenarios, load_scenario

pytestmark = pytest.mark.slow
runner = CliRunner()


@pytest.fixture(scope="module")
def model() -> ChatModel:
    m = make_model("local", cache=False)
    m.setup()
    return m


@pytest.mark.parametrize("home", builtin_scenarios())
def test_every_built_in_home_needs_no_calibration(model: ChatModel, home: str) -> None:
    assert uncalibrated(load_scenario(home).site.labels, model) == []


def test_a_shipped_baseline_is_what_the_model_computes(model: ChatModel) -> None:
    prompts = neutral_prompts(PHRASINGS[0])
    table = shipped(model.cache_identity(), prompts_fingerprint(prompts), model.calibrator.key(prompts))
    assert len(table) > 600  # the tables are found by the model and prompts they record
    forms = [" tooth paste", " cup"]
    rows = [model.score(p, forms) for p in prompts]
    for j, form in enumerate(forms):
        mean, sd = spread_of([row[j] for row in rows])
        # llama.cpp's sums depend a little on the batch's shape (under 0.1 nats per score)
        assert table[form][0] == pytest.approx(mean, abs=0.05)
        assert table[form][1] == pytest.approx(sd, abs=0.05)


def test_calibrate_scores_only_a_new_homes_unknown_forms(tmp_path: Path) -> None:
    data = tiny_scenario_dict()
    data["objects"].append({"id": "zorble_widget", "room": "a_den", "aliases": []})
    home = write_scenario(tmp_path, data)
    first = runner.invoke(app, ["calibrate", "--scenario", str(home), "--json"])
    assert first.exit_code == 0, first.output
    report = json.loads(first.output)
    assert (report["forms"], report["calibrated_now"]) == (7, 1)
    again = json.loads(runner.invoke(app, ["calibrate", "--scenario", str(home), "--json"]).output)
    assert again["calibrated_now"] == 0
