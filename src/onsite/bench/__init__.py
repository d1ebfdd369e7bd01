"""Benchmarks: the paper's Experiment 1 and 2, and the efficiency study, as rerunnable code."""
