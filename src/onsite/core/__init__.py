"""The core layer: skills, skill calls and outcomes, subtasks and their results.

Everything else builds on these plain records; this package imports nothing of onsite's.
"""
