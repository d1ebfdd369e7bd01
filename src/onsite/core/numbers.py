"""Where things are: coordinates and headings as numbers that are numbers (strict: an int or a
float, never a bool or a string such as ``"1.0"``), finite and in range. ``onsite.limits``
holds every other limit; these live here so that the core's poses can use them."""

from __future__ import annotations

import math
from typing import Annotated

from pydantic import Field

MAX_COORDINATE = 100_000.0
"""Metres from a map's origin: a house, or a campus, fits well within it."""
MAX_ANGLE = 8 * math.pi
"""Radians: any heading within a few full turns."""

Coordinate = Annotated[float, Field(allow_inf_nan=False, ge=-MAX_COORDINATE, le=MAX_COORDINATE,
                                    strict=True)]
Angle = Annotated[float, Field(allow_inf_nan=False, ge=-MAX_ANGLE, le=MAX_ANGLE, strict=True)]
