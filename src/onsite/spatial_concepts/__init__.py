"""Spatial concept learning: each robot learns its own on-site knowledge from observations.

A particle filter with fixed-lag rejuvenation (SpCoSLAM 2.0 with a bag of objects) learns
concepts, regions, place words and object labels; the best particle's estimates become a
``RobotKnowledge`` (named places, P(w | i), P(i | o)).
"""

from onsite.spatial_concepts import synthetic
from onsite.spatial_concepts.config import SpatialConceptConfig
from onsite.spatial_concepts.estimates import Estimates
from onsite.spatial_concepts.knowledge_cache import learned_knowledge
from onsite.spatial_concepts.learn_knowledge import (
    Learned,
    SessionAssignment,
    learn,
    learn_robot,
    learn_scenario,
    learn_scenario_sessions,
)
from onsite.spatial_concepts.observations import Observation, read_observations, write_observations
from onsite.spatial_concepts.particle_filter import SpatialConceptLearner
from onsite.spatial_concepts.sessions import generate_sessions

__all__ = [
    "Estimates",
    "Learned",
    "Observation",
    "SessionAssignment",
    "SpatialConceptConfig",
    "SpatialConceptLearner",
    "generate_sessions",
    "learn",
    "learn_robot",
    "learn_scenario",
    "learn_scenario_sessions",
    "learned_knowledge",
    "read_observations",
    "synthetic",
    "write_observations",
]
