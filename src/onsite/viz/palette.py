"""The viewers' colours, each with one meaning: robots, outcomes, heat, rooms (the page's;
the recording takes its robots, outcomes and grey heat from here too).

Robots have saturated hues that are neither the outcomes' green and red nor grey; the heat
scale is grey (no hue), light for 0 to dark for 1, so that heat 0 is never a zone's own tint;
zones are pale tints and gather rooms pale yellow; a robot's map is white, beige and dark brown.
"""

from __future__ import annotations

ROBOT_COLOURS = ["#0d47a1", "#ff9800", "#7b1fa2", "#00bcd4", "#808000", "#e040fb"]
OUTCOME_COLOURS = {"succeeded": "#43a047", "failed": "#e53935"}
HEAT_LOW, HEAT_HIGH = "#d0d0d0", "#474747"
ZONE_FILLS = ["#cfe0f5", "#d3ecd3", "#f8e2cc", "#e6d8f2"]
GATHER_FILL = "#fbe38a"
BACKGROUND = "#fafafa"
HALT_COLOUR = "#000000"
REALLOCATION_COLOUR = "#37474f"
MAP_COLOURS = {"free": "#ffffff", "unknown": "#d7cfc1", "occupied": "#3e2723"}
"""A robot's occupancy map: white free space, beige unmapped space, dark brown walls (no grey:
greys are heat)."""

RGB = tuple[int, int, int]


def rgb(hex_colour: str) -> RGB:
    """``#rrggbb`` as three 0-255 channels."""
    h = hex_colour.lstrip("#")
    return int(h[0:2], 16), int(h[2:4], 16), int(h[4:6], 16)


def robot_colour(index: int) -> str:
    """The identity colour of the robot at ``index`` (in the site's order)."""
    return ROBOT_COLOURS[index % len(ROBOT_COLOURS)]


def heat(p: float) -> str:
    """A probability as a grey: ``HEAT_LOW`` for 0 to ``HEAT_HIGH`` for 1 (the page does the same)."""
    u = min(max(p, 0.0), 1.0)
    lo, hi = rgb(HEAT_LOW), rgb(HEAT_HIGH)
    return "#" + "".join(f"{round(a + (b - a) * u):02x}" for a, b in zip(lo, hi, strict=True))


def palette() -> dict[str, object]:
    """Every colour the page draws with, as its script reads them."""
    return {"robots": ROBOT_COLOURS, "outcomes": OUTCOME_COLOURS, "heat": [HEAT_LOW, HEAT_HIGH],
            "zones": ZONE_FILLS, "gather": GATHER_FILL, "halt": HALT_COLOUR,
            "reallocation": REALLOCATION_COLOUR, "map": MAP_COLOURS}
