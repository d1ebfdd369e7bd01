"""Allocation: each subtask to a robot, grounded in on-site knowledge, by a language model, or
by expected makespan (CP-SAT over the cost model)."""
