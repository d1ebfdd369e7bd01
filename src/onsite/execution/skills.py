"""Re-export of ``onsite.core.skills`` (skills, calls and outcomes live in the core layer)."""

from onsite.core.skills import RETRIEVAL_SKILLS, Outcome, Skill, SkillCall, Status

__all__ = ["RETRIEVAL_SKILLS", "Outcome", "Skill", "SkillCall", "Status"]
