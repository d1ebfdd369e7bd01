"""The paper's reported Experiment 1 results (GPT-4), to print beside ours, never mixed in."""

from __future__ import annotations

PAPER_MODEL = "GPT-4 (reported in the paper)"

# Task allocation success counts across instruction types (the paper's results table).
PAPER_EXP1: dict[str, dict[str, tuple[int, int]]] = {
    "Proposed Method": {"random": (17, 20), "hard": (10, 10), "commonsense": (10, 10),
                        "mixed": (10, 10), "total": (47, 50)},
    "Random Allocation": {"random": (11, 20), "hard": (6, 10), "commonsense": (4, 10),
                          "mixed": (7, 10), "total": (28, 50)},
    "GPT-4 Commonsense Allocation": {"random": (10, 20), "hard": (3, 10), "commonsense": (6, 10),
                                     "mixed": (7, 10), "total": (26, 50)},
}

# Which of our planners reimplements which of the paper's methods.
PAPER_COUNTERPART = {"paper": "Proposed Method", "random": "Random Allocation",
                     "commonsense": "GPT-4 Commonsense Allocation"}
