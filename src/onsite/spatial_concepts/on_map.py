"""Learned places on the robot's own map: goals moved onto free space, regions in walls named."""

from __future__ import annotations

import math

from onsite.core.skills import Pose
from onsite.errors import UsageError
from onsite.knowledge import Place, RobotKnowledge
from onsite.occupancy import Cell, OccupancyMap

DEFAULT_CLEARANCE = 0.3
"""Metres a place's goal keeps from walls and unmapped space (about a small robot's radius)."""


def place_notes(knowledge: RobotKnowledge, grid: OccupancyMap) -> list[str]:
    """One line per place whose region's centre or goal is not on free space of the map."""
    notes = []
    for place in knowledge.places:
        for what, point in (("region's centre", place.mean), ("goal", _xy(place.pose))):
            if point is None:
                continue
            cell = grid.at(*point)
            if cell is not Cell.FREE:
                notes.append(f"{knowledge.robot}: place {place.name!r}: its {what} "
                             f"({point[0]:.2f}, {point[1]:.2f}) is on {_said(cell)} of the map")
    return notes


def on_free_space(knowledge: RobotKnowledge, grid: OccupancyMap,
                  clearance: float = DEFAULT_CLEARANCE) -> tuple[RobotKnowledge, list[str]]:
    """The knowledge with each place's goal on the nearest free cell at least ``clearance`` m
    from walls and unmapped space, and one line for each goal moved; a place with no such cell
    is a usage error naming it."""
    places, notes = [], []
    for place in knowledge.places:
        moved, note = _moved(knowledge.robot, place, grid, clearance)
        places.append(moved)
        notes += [note] if note else []
    return knowledge.model_copy(update={"places": places}), notes


def _moved(robot: str, place: Place, grid: OccupancyMap, clearance: float) -> tuple[Place, str]:
    pose = place.pose
    if pose is None:
        return place, ""
    target = grid.nearest_free(pose.x, pose.y, clearance)
    if target is None:
        raise UsageError(f"{robot}: place {place.name!r}: the map {grid.source} has no free cell "
                         f"{clearance:g} m from walls; lower the clearance or check the map",
                         param="map")
    distance = math.dist(target, (pose.x, pose.y))
    if distance <= grid.resolution * math.sqrt(0.5) + 1e-9:  # already on its (clear) cell
        return place, ""
    note = (f"{robot}: place {place.name!r}: its goal ({pose.x:.2f}, {pose.y:.2f}) is on "
            f"{_said(grid.at(pose.x, pose.y))} or within {clearance:g} m of a wall; moved "
            f"{distance:.2f} m to ({target[0]:.2f}, {target[1]:.2f})")
    new = Pose(x=target[0], y=target[1], yaw=pose.yaw, frame=pose.frame)
    return place.model_copy(update={"pose": new}), note


def _xy(pose: Pose | None) -> tuple[float, float] | None:
    return None if pose is None else (pose.x, pose.y)


def _said(cell: Cell) -> str:
    return {Cell.FREE: "free space", Cell.UNKNOWN: "unknown space",
            Cell.OCCUPIED: "an occupied cell"}[cell]
