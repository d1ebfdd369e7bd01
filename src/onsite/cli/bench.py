"""`onsite bench`: the paper's experiments as benchmarks."""
