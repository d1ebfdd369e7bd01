from __future__ import annotations

import json

import pytest
from pydantic import ValidationError

from onsite.spatial_concepts import SpatialConceptConfig


def test_defaults_are_the_papers_hyperparameters() -> None:
    cfg = SpatialConceptConfig()
    assert (cfg.alpha, cfg.gamma, cfg.beta, cfg.chi, cfg.lambda_o) == (2.0, 0.5, 0.1, 0.1, 0.1)
    assert cfg.m0 == (0.0, 0.0) and cfg.kappa0 == 1.0 and cfg.nu0 == 3.0
    assert cfg.V0 == ((2.0, 0.0), (0.0, 2.0))
    assert (cfg.particles, cfg.lag) == (30, 10)


def test_record_is_plain_json() -> None:
    record = SpatialConceptConfig(alpha=20.0).record()
    assert json.loads(json.dumps(record))["alpha"] == 20.0


@pytest.mark.parametrize("bad", [{"V0": ((1.0, 2.0), (2.0, 1.0))}, {"particles": 0},
                                 {"alphaa": 1.0}, {"nu0": 1.0}])
def test_bad_values_are_rejected(bad: dict[str, object]) -> None:
    with pytest.raises(ValidationError):
        SpatialConceptConfig.model_validate(bad)
