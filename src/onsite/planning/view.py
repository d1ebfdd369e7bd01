"""The planners' view of the robots (re-exported from ``onsite.context``, the knowledge boundary)."""

from onsite.context import PlanningContext, RobotView, planning_view

__all__ = ["PlanningContext", "RobotView", "planning_view"]
