"""The Experiment 1 figure: success rate by instruction type per planner, ours beside the paper's.

Each side names its model; each type's label says how many tasks each bar rests on (n); the
error bars are 95% intervals: over repeats when there are several, else Wilson's for the rate.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np

from onsite import files
from onsite.bench.paper import PAPER_COUNTERPART, PAPER_EXP1
from onsite.bench.summary import wilson
from onsite.bench.tables import summary_types
from onsite.bench.tasks import TASK_TYPES, TYPE_TITLES
from onsite.core.documents import JsonObject
from onsite.extras import require

if TYPE_CHECKING:
    from matplotlib.axes import Axes

# One colour per method, shared by our planner and its counterpart in the paper.
COLOURS = {"paper": "tab:blue", "random": "tab:orange", "commonsense": "tab:green",
           "grounded": "tab:purple", "hybrid": "tab:red", "oracle": "tab:gray"}
COLOURS.update({paper: COLOURS[ours] for ours, paper in PAPER_COUNTERPART.items()})
EXTRA = ["tab:brown", "tab:pink", "tab:olive", "tab:cyan"]


def _colour(name: str, i: int) -> str:
    return COLOURS.get(name, EXTRA[i % len(EXTRA)])


Series = tuple[list[float], list[list[float]]]  # rates; [below, above] error bar lengths


def _rates(s: JsonObject, types: list[str]) -> Series:
    """Success rate per type (and total) and its 95% interval: over repeats, else Wilson's."""
    rates: list[float] = []
    below: list[float] = []
    above: list[float] = []
    repeats = int(s.get("repeats", 1))
    for t in types:
        successes, tasks = s["total"] if t == "total" else s["by_type"].get(t, [0, 0])
        rate = successes / tasks if tasks else 0.0
        ci = s.get("ci95", {}).get(t)
        per_set = tasks / max(repeats, 1)
        if repeats > 1 and ci and ci[1] is not None and per_set:
            lo, hi = rate - ci[1] / per_set, rate + ci[1] / per_set
        else:
            lo, hi = wilson(successes, tasks)
        rates.append(rate)
        below.append(max(rate - lo, 0.0))
        above.append(max(hi - rate, 0.0))
    return rates, [below, above]


def _tasks(s: JsonObject, t: str) -> int:
    return int((s["total"] if t == "total" else s["by_type"].get(t, [0, 0]))[1])


def _ticks(summary: Mapping[str, JsonObject], types: list[str]) -> list[str]:
    """Type names with the tasks each bar rests on (n per planner, the same for all)."""
    first = next(iter(summary.values()), None)
    return [f"{TYPE_TITLES.get(t, t.title())}\nn={_tasks(first, t) if first else 0}" for t in types]


def _bars(ax: Axes, series: Mapping[str, Series], types: list[str], title: str,
          ticks: list[str]) -> None:
    from matplotlib.ticker import PercentFormatter

    x = np.arange(len(types))
    width = 0.8 / max(len(series), 1)
    for i, (name, (rates, errs)) in enumerate(series.items()):
        bars = ax.bar(x + (i - (len(series) - 1) / 2) * width, rates, width, label=name,
                      color=_colour(name, i), yerr=errs, capsize=2, error_kw={"linewidth": 0.8})
        many = len(series) > 3  # narrow bars: small upright labels above them
        for bar, r in zip(bars, rates, strict=True):
            ax.text(bar.get_x() + bar.get_width() / 2, 1.02, f"{r:.0%}", ha="center",
                    va="bottom", fontsize=6 if many else 7, rotation=90 if many else 0)
    ax.set_xticks(x, ticks, fontsize=8)
    ax.set_ylim(0, 1.25)
    ax.set_yticks(np.linspace(0, 1, 6))
    ax.set_title(title, fontsize=10)
    ax.yaxis.set_major_formatter(PercentFormatter(1.0))
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=8, loc="upper center", bbox_to_anchor=(0.5, -0.1),
              ncols=min(len(series), 3), frameon=False)


def model_label(config: Mapping[str, Any]) -> str:
    """Which model the measured side used, and for which planners."""
    model, users = config.get("model"), config.get("model_planners") or []
    if not model:
        return "no language model"
    name = str(model).split(":", 1)[-1].removesuffix(".gguf")
    return f"model {name}" + (f" ({', '.join(users)})" if users else "")


def plot_exp1(summary: dict[str, JsonObject], path: Path, subtitle: str = "",
              config: Mapping[str, Any] | None = None) -> Path:
    """Write the figure to ``path`` (PNG): our planners left, the paper's GPT-4 results right."""
    require("matplotlib", "viz", "the Experiment 1 figure")
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    types = [*summary_types(summary), "total"]
    ours = {name: _rates(s, types) for name, s in summary.items()}
    paper_types = [*TASK_TYPES, "total"]
    paper_summary = {name: {"by_type": r, "total": r["total"]} for name, r in PAPER_EXP1.items()}
    paper = {name: _rates(s, paper_types) for name, s in paper_summary.items()}
    fig = Figure(figsize=(13, 5.2))
    FigureCanvasAgg(fig)  # the Agg canvas: no display, no pyplot state
    left, right = fig.subplots(1, 2, sharey=True)
    measured = "onsite (measured)" + (f", {subtitle}" if subtitle else "")
    _bars(left, ours, types, f"{measured}\n{model_label(config or {})}", _ticks(summary, types))
    _bars(right, paper, paper_types, "Paper (reported, not rerun)\nmodel GPT-4",
          _ticks(paper_summary, paper_types))
    left.set_ylabel("allocation success (95% interval)")
    fig.suptitle("Experiment 1: task allocation success by instruction type (n: tasks per bar; "
                 "error bars: 95% Wilson interval, or over repeats)", fontsize=10)
    fig.tight_layout()
    with files.atomic_output(path, "figure", "plot") as out:  # whole, never through a link
        fig.savefig(out, format=path.suffix[1:] or None, dpi=130)
    return path
