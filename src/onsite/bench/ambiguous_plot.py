"""The everyday-request benchmark's figure: one panel per part, 95% intervals on every bar."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from onsite import files
from onsite.core.documents import JsonObject
from onsite.extras import require

PLOTTED = {"acceptable_rate": "acceptable set", "precision": "precision", "recall": "recall",
           "allocation": "allocated right", "unknown_rejected": "unknown rejected"}
COLUMNS = 3


def _errors(figures: JsonObject, values: list[float]) -> list[list[float]]:
    """Matplotlib's asymmetric error bars from the figures' intervals (none: zero)."""
    spans = figures.get("intervals", {})
    lows = [v - spans[k][0] if k in spans else 0.0 for k, v in zip(PLOTTED, values, strict=True)]
    highs = [spans[k][1] - v if k in spans else 0.0 for k, v in zip(PLOTTED, values, strict=True)]
    return [[max(x, 0.0) for x in lows], [max(x, 0.0) for x in highs]]


def _panel(ax: Any, part: str, by_planner: dict[str, JsonObject]) -> None:
    """One part's grouped bars, labelled with the value and the n they rest on."""
    import numpy as np

    x = np.arange(len(PLOTTED))
    width = 0.8 / max(len(by_planner), 1)
    for i, (planner, figures) in enumerate(by_planner.items()):
        values = [figures.get(k) or 0.0 for k in PLOTTED]
        bars = ax.bar(x + (i - (len(by_planner) - 1) / 2) * width, values, width, label=planner,
                      yerr=_errors(figures, values), capsize=2, error_kw={"elinewidth": 0.8})
        for bar, v in zip(bars, values, strict=True):  # at the foot, clear of the intervals
            ax.text(bar.get_x() + bar.get_width() / 2, 0.03, f"{v:.0%}", ha="center",
                    va="bottom", fontsize=7, color="white")
    first = next(iter(by_planner.values()))
    ax.set_xticks(x, list(PLOTTED.values()), fontsize=7, rotation=20)
    ax.set_title(f"{part}: {first['requests']} requests, {first['unknown_requests']} for "
                 "unknown things", fontsize=9)
    ax.grid(axis="y", alpha=0.3)
    ax.set_ylim(0, 1.35)
    ax.legend(fontsize=7, loc="upper left", ncols=max(len(by_planner), 1))


def plot_ambiguous(summary: dict[str, dict[str, JsonObject]], path: Path,
                   subtitle: str = "") -> Path:
    """Write a PNG: one panel per part (three to a row), each planner's figures as bars with
    their 95% intervals (Wilson for rates, Student-t for recall)."""
    require("matplotlib", "viz", "the everyday-request benchmark's figure")
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    count = max(len(summary), 1)
    cols = min(count, COLUMNS)
    rows = -(-count // cols)
    fig = Figure(figsize=(5.2 * cols, 3.9 * rows))
    FigureCanvasAgg(fig)
    axes = fig.subplots(rows, cols, sharey=True, squeeze=False).ravel()
    for ax, (part, by_planner) in zip(axes, summary.items(), strict=False):
        _panel(ax, part, by_planner)
    for ax in axes[len(summary):]:
        ax.set_visible(False)
    fig.suptitle(f"Everyday requests that name no object{': ' + subtitle if subtitle else ''}"
                 " (bars: 95% intervals)", fontsize=10)
    fig.tight_layout()
    with files.atomic_output(path, "figure", "plot") as out:  # whole, never through a link
        fig.savefig(out, format=path.suffix[1:] or None, dpi=130)
    return path
