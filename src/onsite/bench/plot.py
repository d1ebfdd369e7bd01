"""The Experiment 1 figure: success rate by instruction type per planner, ours beside the paper's."""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import matplotlib.ticker
import numpy as np
from matplotlib.axes import Axes
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from onsite.bench.paper import PAPER_COUNTERPART, PAPER_EXP1
from onsite.bench.tables import summary_types
from onsite.bench.tasks import TASK_TYPES, TYPE_TITLES

# One colour per method, shared by our planner and its counterpart in the paper.
COLOURS = {"paper": "tab:blue", "random": "tab:orange", "commonsense": "tab:green",
           "grounded": "tab:purple", "hybrid": "tab:red", "oracle": "tab:gray"}
COLOURS.update({paper: COLOURS[ours] for ours, paper in PAPER_COUNTERPART.items()})
EXTRA = ["tab:brown", "tab:pink", "tab:olive", "tab:cyan"]


def _colour(name: str, i: int) -> str:
    return COLOURS.get(name, EXTRA[i % len(EXTRA)])


def _rates(s: dict[str, Any], types: list[str]) -> tuple[list[float], list[float] | None]:
    """Success rate per type (and total) and, over repeats, the 95% CI half-width as a rate."""
    rates, errs = [], []
    repeats = int(s.get("repeats", 1))
    for t in types:
        successes, tasks = s["total"] if t == "total" else s["by_type"].get(t, [0, 0])
        rates.append(successes / tasks if tasks else 0.0)
        ci = s.get("ci95", {}).get(t)
        per_set = tasks / max(repeats, 1)
        errs.append(ci[1] / per_set if ci and ci[1] is not None and per_set else 0.0)
    return rates, errs if repeats > 1 else None


def _bars(ax: Axes, series: Mapping[str, tuple[list[float], list[float] | None]], types: list[str],
          title: str) -> None:
    x = np.arange(len(types))
    width = 0.8 / max(len(series), 1)
    for i, (name, (rates, errs)) in enumerate(series.items()):
        bars = ax.bar(x + (i - (len(series) - 1) / 2) * width, rates, width, label=name,
                      color=_colour(name, i), yerr=errs, capsize=3 if errs else 0)
        many = len(series) > 3  # narrow bars: small upright labels above them
        for bar, r in zip(bars, rates, strict=True):
            ax.text(bar.get_x() + bar.get_width() / 2, r + 0.015, f"{r:.0%}", ha="center",
                    va="bottom", fontsize=6 if many else 7, rotation=90 if many else 0)
    ax.set_xticks(x, [TYPE_TITLES.get(t, t.title()) for t in types], fontsize=8)
    ax.set_ylim(0, 1.25)
    ax.set_yticks(np.linspace(0, 1, 6))
    ax.set_title(title, fontsize=10)
    ax.yaxis.set_major_formatter(matplotlib.ticker.PercentFormatter(1.0))
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.1),
              ncols=min(len(series), 3), frameon=False)


def plot_exp1(summary: dict[str, dict[str, Any]], path: Path, subtitle: str = "") -> Path:
    """Write the figure to ``path`` (PNG): our planners left, the paper's GPT-4 results right."""
    types = [*summary_types(summary), "total"]
    ours = {name: _rates(s, types) for name, s in summary.items()}
    paper = {name: ([r[t][0] / r[t][1] for t in [*TASK_TYPES, "total"]], None)
             for name, r in PAPER_EXP1.items()}
    fig = Figure(figsize=(13, 4.8))
    FigureCanvasAgg(fig)  # the Agg canvas: no display, no pyplot state
    left, right = fig.subplots(1, 2, sharey=True)
    _bars(left, ours, types, f"onsite (measured){': ' + subtitle if subtitle else ''}")
    _bars(right, paper, [*TASK_TYPES, "total"], "Paper, GPT-4 (reported, not rerun)")
    left.set_ylabel("allocation success")
    fig.suptitle("Experiment 1: task allocation success by instruction type", fontsize=11)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=130)
    return path
