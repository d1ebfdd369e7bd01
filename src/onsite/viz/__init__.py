"""Seeing a run: MCAP recordings for Foxglove and a one-file HTML replay page."""

from onsite.viz.floorplan import FloorPlan, floor_plan
from onsite.viz.page import render_page, write_page
from onsite.viz.replay import Replay, build_replay

__all__ = ["FloorPlan", "Replay", "build_replay", "floor_plan", "render_page", "write_page"]
