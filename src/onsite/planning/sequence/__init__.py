"""Sequencing: each robot's next skill call, grounded, by the language model's dialogue, or by
Bayesian search over its belief."""
