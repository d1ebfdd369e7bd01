"""The fleet benchmark's figure: makespan / oracle and success per planner, per scenario.

Every bar says what it rests on: the makespan ratio is over the tasks both the planner and the
oracle completed (n above the bar, its 95% CI as the error bar, hatched and marked "few" when
it rests on fewer than ``FEW`` tasks); success carries its 95% Wilson interval over the tasks.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np

from onsite import files
from onsite.bench.summary import wilson
from onsite.core.documents import JsonObject
from onsite.extras import require

if TYPE_CHECKING:
    from matplotlib.axes import Axes

FEW = 5  # a ratio over fewer completed tasks is marked as resting on few


def _ratio_bars(ax: Axes, xs: np.ndarray, width: float, rows: list[JsonObject | None],
                label: str, colour: str) -> None:
    """Makespan / oracle with its CI, n above each bar, hatched when n is small."""
    for x, r in zip(xs, rows, strict=True):
        v = r.get("makespan_vs_oracle") if r else None
        if not r or not v:
            if r:
                ax.text(x, 0.02, f"n=0/{r['tasks']}", ha="center", fontsize=6, rotation=90)
            continue
        n, few = r.get("paired", 0), r.get("paired", 0) < FEW
        ax.bar(x, v[0], width, yerr=v[1] if v[1] is not None else None, capsize=2,
               color=colour, label=label,
               hatch="//" if few else None, alpha=0.5 if few else 1.0)
        label = "_"
        ax.text(x, v[0] + (v[1] or 0.0) + 0.03, f"n={n}/{r['tasks']}" + (" few" if few else ""),
                ha="center", va="bottom", fontsize=6, rotation=90)


def _success_bars(ax: Axes, xs: np.ndarray, width: float, rows: list[JsonObject | None],
                  label: str, colour: str) -> None:
    """Share of tasks completed with its 95% Wilson interval."""
    rate = [r["success"] if r else np.nan for r in rows]
    lo_hi = [wilson(round(r["success"] * r["tasks"]), r["tasks"]) if r else (np.nan, np.nan)
             for r in rows]
    err = np.array([[max(p - lo, 0.0) for p, (lo, _) in zip(rate, lo_hi, strict=True)],
                    [max(hi - p, 0.0) for p, (_, hi) in zip(rate, lo_hi, strict=True)]])
    ax.bar(xs, rate, width, yerr=err, capsize=2, label=label, color=colour)


def plot_fleet(summary: dict[str, JsonObject], path: Path,
               config: JsonObject | None = None) -> Path:
    """Two panels of grouped bars (scenarios on x, one bar per planner); a PNG at ``path``."""
    require("matplotlib", "viz", "the fleet benchmark's figure")
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    config = config or {}
    scenarios = list(dict.fromkeys(s["scenario"] for s in summary.values()))
    planners = list(dict.fromkeys(s["planner"] for s in summary.values()))
    fig = Figure(figsize=(max(7.0, 1.8 * len(scenarios) * max(len(planners) / 3, 1)), 7.0))
    FigureCanvasAgg(fig)
    top, bottom = fig.subplots(2, 1, sharex=True)
    x, width = np.arange(len(scenarios)), 0.8 / max(len(planners), 1)
    colours = [f"C{i}" for i in range(len(planners))]
    for i, p in enumerate(planners):
        rows = [summary.get(f"{sc}/{p}") for sc in scenarios]
        _ratio_bars(top, x + i * width, width, rows, p, colours[i])
        _success_bars(bottom, x + i * width, width, rows, p, colours[i])
    top.axhline(1.15, color="grey", linestyle="--", linewidth=1, label="1.15 x oracle")
    top.set_ylabel("makespan / oracle\n(tasks both completed; 95% CI)")
    top.set_ylim(0, top.get_ylim()[1] * 1.25)
    bottom.set_ylabel("tasks completed\n(95% Wilson interval)")
    bottom.set_ylim(0, 1.1)
    tasks = max((s["tasks"] for s in summary.values()), default=0)
    bottom.set_xticks(x + width * (len(planners) - 1) / 2, scenarios, rotation=15)
    top.legend(fontsize=8, ncols=min(len(planners) + 1, 4))
    model = config.get("model") or "no language model"
    fig.suptitle(f"onsite bench fleet: {tasks} tasks per scenario, seed {config.get('seed', '-')}, "
                 f"{config.get('knowledge', '')} knowledge, model: {model}\n"
                 f"hatched: the ratio rests on fewer than {FEW} completed tasks", fontsize=9)
    fig.tight_layout()
    with files.atomic_output(path, "figure", "plot") as out:  # whole, never through a link
        fig.savefig(out, format=path.suffix[1:] or None, dpi=120)
    return path
