"""Benchmark tables as plain rows (headers + cells), for the terminal and for Markdown."""

from __future__ import annotations

from typing import Any

from onsite.bench.paper import PAPER_EXP1
from onsite.bench.tasks import TASK_TYPES, TYPE_TITLES, type_order
from onsite.core.documents import JsonObject

Rows = tuple[list[str], list[list[str]]]


def cell(by: list[int] | tuple[int, int], ci: list[Any] | None, repeats: int) -> str:
    """``17/20`` for one task set; ``16.3 ± 1.2 /20`` (mean per set, 95% CI) over repeats."""
    successes, tasks = by
    if repeats <= 1 or ci is None:
        return f"{successes}/{tasks}"
    half = "" if ci[1] is None else f" ± {ci[1]:.1f}"
    return f"{ci[0]:.1f}{half} /{tasks // repeats}"


def exp1_rows(summary: dict[str, JsonObject]) -> Rows:
    """Our planners in the paper's layout: success per instruction type and in total."""
    types = summary_types(summary)
    headers = ["planner (ours)", *[TYPE_TITLES.get(t, t) for t in types], "Total"]
    rows = []
    for name, s in summary.items():
        k = int(s.get("repeats", 1))
        ci = s.get("ci95", {})
        cells = [cell(s["by_type"].get(t, [0, 0]), ci.get(t), k) for t in types]
        rows.append([name, *cells, cell(s["total"], ci.get("total"), k)])
    return headers, rows


def exp1_metric_rows(summary: dict[str, JsonObject]) -> Rows:
    """Our planners: subtask allocation accuracy, decomposition exact match, cost per instruction."""
    headers = ["planner (ours)", "subtask accuracy", "decomposition exact", "LLM calls/task",
               "of them cached", "prompt tokens/task (uncached)", "seconds/task"]
    rows = [[name, f"{s['subtask_accuracy']:.3f}", f"{s['decomposition_exact']:.3f}",
             f"{s['llm_calls_per_task']:.2f}", f"{s.get('cached_calls_per_task', 0.0):.2f}",
             f"{s['prompt_tokens_per_task']:.0f}", f"{s['seconds_per_task']:.3f}"]
            for name, s in summary.items()]
    return headers, rows


def paper_rows() -> Rows:
    """The paper's table, as reported (GPT-4)."""
    headers = ["method (paper, GPT-4)", *[TYPE_TITLES[t] for t in TASK_TYPES], "Total"]
    rows = [[name, *[f"{a}/{b}" for a, b in (r[t] for t in [*TASK_TYPES, "total"])]]
            for name, r in PAPER_EXP1.items()]
    return headers, rows


def efficiency_rows(summary: dict[str, JsonObject]) -> Rows:
    """Per planner or reference: tasks completed, objects delivered, makespan, travel and skill
    calls per task (mean ± 95% CI), and ratios to the oracle (tasks both completed/all tasks)."""
    headers = ["planner", "completed", "delivered", "makespan s", "travel m", "skill calls",
               "makespan ÷ oracle", "travel ÷ oracle", "calls ÷ oracle"]
    rows = []
    for name, s in summary.items():
        r = s.get("vs_oracle", {})
        rows.append([name, f"{s['completion']:.3f}", f"{s['objects_delivered']:.3f}",
                     _pm(s["makespan"]), _pm(s["travel"]), _pm(s["skill_calls"]),
                     *[_ratios(r, m) for m in ("makespan", "travel", "skill_calls")]])
    return headers, rows


def markdown(rows: Rows) -> str:
    """A GitHub Markdown table."""
    headers, body = rows
    lines = ["| " + " | ".join(headers) + " |", "|" + "---|" * len(headers)]
    lines += ["| " + " | ".join(r) + " |" for r in body]
    return "\n".join(lines)


def summary_types(summary: dict[str, JsonObject]) -> list[str]:
    """The type labels of a summary, the paper's four first."""
    return type_order(t for s in summary.values() for t in s["by_type"])


def _pm(v: list[Any]) -> str:
    return f"{v[0]:.1f}" + ("" if v[1] is None else f" ± {v[1]:.1f}")


def _ratios(r: dict[str, float | None], metric: str) -> str:
    """``paired / all tasks`` ratios to the oracle; ``-`` for the oracle itself."""
    if not r:
        return "-"
    return "/".join("-" if v is None else f"{v:.2f}" for v in (r.get(metric), r.get(f"{metric}_all")))
