"""Decomposition by the lexicon: one retrieval subtask per known object the instruction names."""

from __future__ import annotations

from onsite.planning.lexicon import Lexicon
from onsite.planning.types import Decomposition, DecompositionStatus, make_subtasks


def decompose_by_lexicon(instruction: str, lexicon: Lexicon) -> Decomposition:
    """Find every known object named in ``instruction``; say so clearly when there is none."""
    objects = lexicon.find(instruction)
    if not objects:
        known = ", ".join(sorted(lexicon.labels))
        return Decomposition(
            subtasks=[],
            status=DecompositionStatus.NO_KNOWN_OBJECTS,
            notes=[f"the instruction names no known object; known objects: {known}"],
        )
    return Decomposition(subtasks=make_subtasks(objects), status=DecompositionStatus.OK)
