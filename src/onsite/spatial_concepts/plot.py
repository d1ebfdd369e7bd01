"""Pictures of learned knowledge: region ellipses on the floor plan and the P(i | o) heatmap."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from onsite.extras import require
from onsite.files import atomic_output
from onsite.knowledge import RobotKnowledge
from onsite.occupancy import OccupancyMap
from onsite.scenario import Scenario
from onsite.spatial_concepts.learn_knowledge import Learned
from onsite.spatial_concepts.observations import Observation

if TYPE_CHECKING:
    from matplotlib.axes import Axes
    from matplotlib.figure import Figure

COLOURS: list[tuple[float, float, float]] = [
    (0.122, 0.467, 0.706), (1.0, 0.498, 0.055), (0.173, 0.627, 0.173), (0.839, 0.153, 0.157),
    (0.580, 0.404, 0.741), (0.549, 0.337, 0.294), (0.890, 0.467, 0.761), (0.498, 0.498, 0.498),
    (0.737, 0.741, 0.133), (0.090, 0.745, 0.812),
]
"""matplotlib's tab10 colours."""


def _figure(size: tuple[float, float], what: str) -> Figure:
    """A figure on the Agg canvas (no display, no pyplot state); UsageError without matplotlib."""
    require("matplotlib", "viz", what)
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    fig = Figure(figsize=size)
    FigureCanvasAgg(fig)
    return fig


def plot_knowledge(
    knowledge: dict[str, RobotKnowledge], path: Path, scenario: Scenario | None = None,
    grid: OccupancyMap | None = None,
) -> Path:
    """Write one row per robot (floor plan with 2-sigma ellipses, heatmap) to a PNG; drawn on
    the robot's own map when ``grid`` is given (free white, unknown grey, occupied black)."""
    rows = len(knowledge)
    fig = _figure((15, 5.6 * rows), "a knowledge plot")
    axes = fig.subplots(rows, 2, squeeze=False, gridspec_kw={"width_ratios": [1.1, 1]})
    for k, (plan, heat) in zip(knowledge.values(), axes, strict=True):
        if grid is not None:
            _occupancy(plan, grid)
        _floor_plan(plan, k, scenario)
        _heatmap(heat, k)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    _save(fig, path, "out")
    return path


def _floor_plan(ax: Axes, k: RobotKnowledge, scenario: Scenario | None) -> None:
    """Room outlines (from the scenario) and each place's 2-sigma ellipse, labelled."""
    from matplotlib.patches import Ellipse, Polygon

    if scenario is not None and k.robot in scenario.robots:
        for room in scenario.rooms_of(k.robot):
            ax.add_patch(Polygon(room.vertices, closed=True, fill=False, lw=1.2, ec="0.45"))
            x0, y0 = np.min(room.vertices, axis=0)
            ax.text(x0 + 0.1, y0 + 0.1, room.id, fontsize=7, color="0.45", va="bottom")
    for n, place in enumerate(k.places):
        if place.mean is None or place.covariance is None:
            continue
        colour = COLOURS[n % len(COLOURS)]
        centre = (place.mean[0], place.mean[1])
        width, height, angle = _ellipse(np.asarray(place.covariance), sigmas=2.0)
        ax.add_patch(Ellipse(centre, width, height, angle=angle, fc=(*colour, 0.18),
                             ec=colour, lw=2))
        ax.plot(*centre, "o", color=colour, ms=4)
        ax.annotate(place.name, centre, xytext=(0, 6), textcoords="offset points",
                    ha="center", fontsize=9, weight="bold", color=colour)
    ax.set_aspect("equal")
    ax.autoscale_view()
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.set_title(f"{k.robot}: learned regions (2-sigma ellipses)")


def _occupancy(ax: Axes, grid: OccupancyMap) -> None:
    """The occupancy grid under the plan, in the map frame (its origin's yaw aside)."""
    shade = np.choose(grid.cells, [1.0, 0.75, 0.0])  # free, unknown, occupied
    ax.imshow(shade, cmap="gray", vmin=0.0, vmax=1.0, origin="lower", extent=grid.extent(),
              interpolation="nearest", zorder=0)


def _ellipse(cov: np.ndarray, sigmas: float) -> tuple[float, float, float]:
    """Width, height and angle (degrees) of the ``sigmas`` ellipse of a 2x2 covariance."""
    values, vectors = np.linalg.eigh(cov)
    values = np.maximum(values, 1e-9)
    angle = float(np.degrees(np.arctan2(vectors[1, 1], vectors[0, 1])))
    return 2 * sigmas * float(np.sqrt(values[1])), 2 * sigmas * float(np.sqrt(values[0])), angle


def _heatmap(ax: Axes, k: RobotKnowledge) -> None:
    """P(i | o): rows objects, columns places, values written in, the row maximum in bold."""
    names, objects = k.place_names(), list(k.objects)
    table = np.array([[k.objects[o].presence.get(p, 0.0) for p in names] for o in objects])
    if table.size == 0:
        ax.set_axis_off()
        ax.set_title(f"{k.robot}: no objects detected")
        return
    ax.imshow(table, cmap="Blues", vmin=0.0, vmax=1.0, aspect="auto")
    for (i, j), v in np.ndenumerate(table):
        best = j == int(np.argmax(table[i]))
        ax.text(j, i, f"{v:.2f}", ha="center", va="center", fontsize=8,
                weight="bold" if best else "normal", color="white" if v > 0.6 else "black")
    ax.set_xticks(range(len(names)), names, rotation=30, ha="right")
    ax.set_yticks(range(len(objects)), objects)
    ax.set_title(f"{k.robot}: P(place | object)")


def plot_sessions(
    observations: Sequence[Observation], learned: Learned, path: Path,
    truth: Sequence[str] | None = None,
) -> Path:
    """Sessions coloured by learned region, with each place's 2-sigma ellipse; beside the truth."""
    panels = 1 if truth is None else 2
    fig = _figure((7.5 * panels, 6), "a sessions plot")
    axes = fig.subplots(1, panels, squeeze=False)
    xy = np.array([(o.x, o.y) for o in observations])
    _scatter(axes[0, 0], xy, [s.region for s in learned.sessions], "learned regions")
    _outlines(axes[0, 0], learned.knowledge)
    if truth is not None:
        _scatter(axes[0, 1], xy, list(truth), "true places")
    fig.tight_layout()
    _save(fig, path, "plot")
    return path


def _outlines(ax: Axes, k: RobotKnowledge) -> None:
    """Each place's 2-sigma ellipse as an outline, named at its centre."""
    from matplotlib.patches import Ellipse

    for n, place in enumerate(k.places):
        if place.mean is None or place.covariance is None:
            continue
        width, height, angle = _ellipse(np.asarray(place.covariance), sigmas=2.0)
        colour = COLOURS[n % len(COLOURS)]
        ax.add_patch(Ellipse((place.mean[0], place.mean[1]), width, height, angle=angle,
                             fill=False, ec=colour, lw=1.5))
        ax.annotate(place.name, (place.mean[0], place.mean[1]), fontsize=8, ha="center")


def _scatter(ax: Axes, xy: np.ndarray, labels: Sequence[object], title: str) -> None:
    """Positions coloured by label (a colour per distinct label, cycling)."""
    ids = {v: n for n, v in enumerate(dict.fromkeys(labels))}
    colours = [COLOURS[ids[v] % len(COLOURS)] for v in labels]
    ax.scatter(xy[:, 0], xy[:, 1], c=colours, s=14)
    ax.set_aspect("equal")
    ax.set_title(f"{title} ({len(ids)})")


def _save(fig: Figure, path: Path, param: str) -> None:
    """The figure as ``path``'s format, written whole and never through a symbolic link."""
    with atomic_output(path, "figure", param) as out:
        fig.savefig(out, format=path.suffix[1:] or None, dpi=110)
