"""Hyperparameters of the spatial concept learner, with the paper's values as defaults."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel, ConfigDict, Field, model_validator

Matrix2 = tuple[tuple[float, float], tuple[float, float]]


class SpatialConceptConfig(BaseModel):
    """One typed config; recorded in every learned knowledge file (``source.config``)."""

    model_config = ConfigDict(extra="forbid", frozen=True)

    alpha: float = Field(default=2.0, gt=0, description="concept CRP concentration")
    gamma: float = Field(default=0.5, gt=0, description="region CRP concentration")
    beta: float = Field(default=0.1, gt=0, description="Dirichlet prior of place words")
    chi: float = Field(default=0.1, gt=0, description="Dirichlet prior of image features")
    lambda_o: float = Field(default=0.1, gt=0, description="Dirichlet prior of object labels")
    m0: tuple[float, float] = Field(default=(0.0, 0.0), description="NIW mean (centred frame)")
    kappa0: float = Field(default=1.0, gt=0, description="NIW mean strength")
    V0: Matrix2 = Field(default=((2.0, 0.0), (0.0, 2.0)), description="inverse-Wishart scale")
    nu0: float = Field(default=3.0, gt=1, description="inverse-Wishart degrees of freedom")
    particles: int = Field(default=30, ge=1)
    lag: int = Field(default=10, ge=1, description="fixed-lag rejuvenation window")
    centre: bool = Field(default=True, description="shift positions so the area's centre is 0")
    resample: Literal["systematic", "multinomial"] = "systematic"
    ess_threshold: float = Field(default=0.5, ge=0, le=1, description="of the particle count")
    min_region_mass: float = Field(default=0.02, ge=0, lt=1, description="drop smaller regions")
    top_words: int = Field(default=5, ge=1, description="place words kept per region")
    merge_duplicate_names: bool = Field(default=True, description="one place per name word")
    object_table: Literal["rate", "multinomial"] = Field(
        default="rate", description="xi read as detections per session, or per object token"
    )
    position_prior: Literal["fixed", "adaptive"] = Field(
        default="fixed", description="V0 and kappa0 as given, or derived from the data's scale"
    )
    feature_weight: float = Field(default=1.0, gt=0, le=1000,
                                  description="feature counts of one session (histogram total)")
    feature_prior: Literal["uniform", "empirical"] = Field(
        default="uniform", description="Dir(chi) base measure: uniform or the log's mean histogram"
    )
    feature_floor: float = Field(default=0.005, ge=0, lt=1,
                                 description="feature values below this share are dropped")
    word_weights: Literal["uniform", "informative"] = Field(
        default="uniform", description="every word a place name (the paper), or each word "
        "weighed by its information about the regions (needs sweeps)")
    sweeps: int = Field(default=0, ge=0, le=100,
                        description="Gibbs sweeps over every session after the online pass")
    split_merge: bool = Field(default=False,
                              description="with sweeps: split and merge moves of whole groups")

    @model_validator(mode="after")
    def _positive_definite(self) -> SpatialConceptConfig:
        (a, b), (c, d) = self.V0
        if not (a > 0 and d > 0 and b == c and a * d - b * c > 0):
            raise ValueError("V0 must be a symmetric positive definite 2x2 matrix")
        return self

    @model_validator(mode="after")
    def _weights_need_sweeps(self) -> SpatialConceptConfig:
        if self.word_weights == "informative" and not self.sweeps:
            raise ValueError("word_weights 'informative' needs sweeps >= 1: the weights are "
                             "computed from the regions of the online pass, then swept")
        return self

    @classmethod
    def for_logs(cls, **changes: object) -> SpatialConceptConfig:
        """The defaults for robots' logs of unknown scale, chosen leave-one-log-out.

        gamma = 0.1 (SpCoSLAM 2.0's code) and the paper's alpha = 2, the values chosen without
        each development log (``benchmarks/spatial_concepts.py --lolo``); V0 and kappa0 derived from the
        data (``position_prior="adaptive"``); image features as one unit of counts per session
        under the log's mean histogram; three Gibbs sweeps over every session at the end, each
        after split and merge moves of whole concepts and regions; each word weighed by what
        it says about the regions (``word_weights="informative"``).
        """
        base: dict[str, object] = {"alpha": 2.0, "gamma": 0.1, "position_prior": "adaptive",
                                   "feature_prior": "empirical", "sweeps": 3,
                                   "split_merge": True, "word_weights": "informative"}
        return cls.model_validate({**base, **changes})

    def record(self) -> dict[str, object]:
        """The hyperparameters as plain JSON data, for ``RobotKnowledge.source``."""
        return self.model_dump(mode="json")
