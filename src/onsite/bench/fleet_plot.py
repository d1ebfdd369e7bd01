"""The fleet benchmark's figure: makespan / oracle and success per planner, per scenario."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure


def plot_fleet(summary: dict[str, dict[str, Any]], path: Path) -> Path:
    """Two panels of grouped bars (scenarios on x, one bar per planner); a PNG at ``path``."""
    scenarios = list(dict.fromkeys(s["scenario"] for s in summary.values()))
    planners = list(dict.fromkeys(s["planner"] for s in summary.values()))
    fig = Figure(figsize=(max(6.0, 1.6 * len(scenarios) * max(len(planners) / 3, 1)), 6.5))
    FigureCanvasAgg(fig)
    top, bottom = fig.subplots(2, 1, sharex=True)
    x, width = np.arange(len(scenarios)), 0.8 / max(len(planners), 1)
    for i, p in enumerate(planners):
        rows = [summary.get(f"{sc}/{p}") for sc in scenarios]
        ratio = [(r["makespan_vs_oracle"] or [np.nan])[0] if r else np.nan for r in rows]
        success = [r["success"] if r else np.nan for r in rows]
        top.bar(x + i * width, ratio, width, label=p)
        bottom.bar(x + i * width, success, width, label=p)
    top.axhline(1.15, color="grey", linestyle="--", linewidth=1, label="1.15 x oracle")
    top.set_ylabel("makespan / oracle (completed tasks)")
    bottom.set_ylabel("tasks completed")
    bottom.set_ylim(0, 1.05)
    bottom.set_xticks(x + width * (len(planners) - 1) / 2, scenarios, rotation=15)
    top.legend(fontsize=8, ncols=min(len(planners) + 1, 4))
    fig.suptitle("onsite bench fleet")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    return path
