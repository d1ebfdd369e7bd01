"""Numbers that are numbers (strict: an int or a float, never a bool or a string such as
``"1.0"``), finite and in range: where things are, and the times, counts and scores a run makes.
``onsite.limits`` holds every other limit (and re-exports these); these live here so that the
core's poses and outcomes, a run's trace and the planners' results can use them."""

from __future__ import annotations

import math
from typing import Annotated

from pydantic import Field

MAX_COORDINATE = 100_000.0
"""Metres from a map's origin: a house, or a campus, fits well within it."""
MAX_ANGLE = 8 * math.pi
"""Radians: any heading within a few full turns."""
MAX_DURATION = 86_400.0
"""Seconds one skill call takes at most (a day), and any timeout or expected time of one."""
MAX_ROBOT_STEPS = 20_000
"""Skill calls one robot makes in one run at most (an executor's step limit is at most this)."""
MAX_RUN_SECONDS = 1e9
"""Seconds on a run's clock (simulated, or the wall's since the run began), about 31 years: a
step, a hand-over and the makespan fall within it. A run stops each robot a day short of it, so
that no step can end past it (100 robots each running 200 day-long skills one after another
would reach it; a wall-clock run would need 31 years)."""
MAX_EXPECTED_SECONDS = 1e21
"""Seconds a planner's estimate (a subtask's expected cost, an allocation's expected makespan)
takes at most: within the input limits (trips along 499 doors of at most 283 km at the slowest
speed of 0.01 m/s, three tries each way, 500 places searched in turn, 5,000 objects for one
robot, a time scale of 1,000) an estimate stays under 3e20 s."""
MAX_LOGPROB = 1e6
"""The largest magnitude of a language model's log-probability of a continuation (a token's is
a few hundred at most): a backend's score past it, or not finite, is an unusable answer."""
MAX_SCORE = 1e9
"""The largest magnitude of a planner's score: a probability, a marginal, a language model's
log-probability or PMI (within ``MAX_LOGPROB``, twice it) or a standard score over the labels."""

Coordinate = Annotated[float, Field(allow_inf_nan=False, ge=-MAX_COORDINATE, le=MAX_COORDINATE,
                                    strict=True)]
Angle = Annotated[float, Field(allow_inf_nan=False, ge=-MAX_ANGLE, le=MAX_ANGLE, strict=True)]
Probability = Annotated[float, Field(allow_inf_nan=False, ge=0.0, le=1.0, strict=True)]
Seconds = Annotated[float, Field(allow_inf_nan=False, ge=0.0, le=MAX_DURATION, strict=True)]
"""Seconds of one skill call (its duration) or of a setting about one (0 to ``MAX_DURATION``)."""
RunSeconds = Annotated[float, Field(allow_inf_nan=False, ge=0.0, le=MAX_RUN_SECONDS, strict=True)]
"""A time on a run's clock: seconds since the run began (0 to ``MAX_RUN_SECONDS``)."""
ExpectedSeconds = Annotated[float, Field(allow_inf_nan=False, ge=0.0, le=MAX_EXPECTED_SECONDS,
                                         strict=True)]
"""A planner's estimate of seconds (0 to ``MAX_EXPECTED_SECONDS``)."""
Score = Annotated[float, Field(allow_inf_nan=False, ge=-MAX_SCORE, le=MAX_SCORE, strict=True)]
"""A planner's score (``-MAX_SCORE`` to ``MAX_SCORE``)."""
StepNumber = Annotated[int, Field(ge=1, le=MAX_ROBOT_STEPS, strict=True)]
"""A robot's step in a run, from 1 (to ``MAX_ROBOT_STEPS``)."""


def sound_pose(position: tuple[float, ...], rotation: tuple[float, ...]) -> bool:
    """Whether a pose from outside (tf, a detector) can be taken: every coordinate finite and
    within ``MAX_COORDINATE``, the rotation quaternion finite and not zero."""
    return (all(math.isfinite(v) and abs(v) <= MAX_COORDINATE for v in position)
            and all(math.isfinite(v) for v in rotation) and math.hypot(*rotation) >= 1e-9)
