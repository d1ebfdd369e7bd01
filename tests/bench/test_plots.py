"""The figures say what they rest on: the model, n and the intervals; a bar on few tasks says so."""

from __future__ import annotations

from pathlib import Path
from typing import Any

import pytest
from matplotlib.figure import Figure

from onsite.bench import fleet_plot
from onsite.bench.plot import _rates, model_label
from onsite.bench.summary import wilson


def test_one_task_set_gets_wilson_intervals() -> None:
    s = {"by_type": {"random": [10, 20]}, "total": [10, 20], "repeats": 1}
    rates, (below, above) = _rates(s, ["random", "total"])
    lo, hi = wilson(10, 20)
    assert rates[0] == 0.5 and below[0] == pytest.approx(0.5 - lo) and above[0] == pytest.approx(hi - 0.5)
    assert 0.1 < below[0] < 0.3


def test_the_measured_side_names_its_model() -> None:
    config = {"model": "local:SmolLM2-135M-Instruct.Q4_1.gguf", "model_planners": ["hybrid"]}
    assert model_label(config) == "model SmolLM2-135M-Instruct.Q4_1 (hybrid)"
    assert model_label({"model": None}) == "no language model"


def _row(planner: str, success: float, paired: int, ratio: list[float | None] | None) -> dict[str, Any]:
    return {"scenario": "s", "planner": planner, "tasks": 20, "success": success,
            "completed": round(success * 20), "paired": paired, "makespan_vs_oracle": ratio}


def test_a_ratio_on_few_tasks_is_marked_and_every_bar_has_its_n(
        tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> None:
    texts: list[str] = []
    saved: list[Figure] = []
    monkeypatch.setattr(Figure, "savefig", lambda self, *a, **k: saved.append(self))
    summary = {"s/grounded": _row("grounded", 1.0, 20, [1.2, 0.1]),
               "s/random": _row("random", 0.05, 1, [1.1, None]),
               "s/oracle": _row("oracle", 1.0, 20, [1.0, 0.0])}
    fleet_plot.plot_fleet(summary, tmp_path / "f.png", {"model": None, "seed": 0,
                                                        "knowledge": "learned"})
    fig = saved[0]
    texts = [t.get_text() for ax in fig.axes for t in ax.texts]
    assert "n=1/20 few" in texts and texts.count("n=20/20") == 2
    title = fig.get_suptitle()
    assert "no language model" in title and "fewer than 5" in title
