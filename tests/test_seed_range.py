"""One seed range everywhere: the command line's --seed, a run's spec and a saved run."""

from __future__ import annotations

import numpy as np
import pytest
from pydantic import ValidationError

from helpers import cli_one_line_error
from onsite.cli.app import seed_option
from onsite.limits import MAX_SEED
from onsite.planning.planners.registry import make_planner
from onsite.runs.result import RunResult
from onsite.runs.spec import RunSpec


def test_the_seed_option_takes_the_range_of_seed() -> None:
    option = seed_option("the test")
    assert (option.min, option.max) == (0, MAX_SEED)


def test_a_seed_past_the_range_is_one_line(capsys: pytest.CaptureFixture[str]) -> None:
    line = cli_one_line_error(capsys, "run", "x", "--seed", str(MAX_SEED + 1))
    assert "--seed" in line and str(MAX_SEED) in line, line


def test_the_largest_seed_runs_and_is_saved(capsys: pytest.CaptureFixture[str]) -> None:
    from onsite.cli import run_cli

    code = run_cli(["run", "find the banana", "--knowledge", "paper_tables", "--planner",
                    "grounded", "--seed", str(MAX_SEED), "--json"])
    run = RunResult.model_validate_json(capsys.readouterr().out)
    assert code == 0 and run.seed == MAX_SEED


@pytest.mark.parametrize("seed", [-1, MAX_SEED + 1, 1.0, True, "3"])
def test_spec_and_result_refuse_what_the_option_refuses(seed: object) -> None:
    with pytest.raises(ValidationError, match="seed"):
        RunSpec(instruction="x", planner=make_planner("grounded"), seed=seed)
    with pytest.raises(ValidationError, match="seed"):
        RunResult.model_validate({"seed": seed})
    assert RunSpec(instruction="x", planner=make_planner("grounded"), seed=MAX_SEED).seed == MAX_SEED


def test_numpy_takes_every_seed_in_the_range() -> None:
    for seed in (0, MAX_SEED):
        assert np.random.default_rng(seed).integers(10) >= 0
        assert np.random.default_rng([seed, 7]).integers(10) >= 0
        assert np.random.RandomState(seed).randint(10) >= 0  # the legacy generator's limit is ours
