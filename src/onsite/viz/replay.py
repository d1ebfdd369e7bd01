"""A replay: one run with the floor plan, the robots' motion and their knowledge, ready to draw.

Both viewers (the MCAP recording and the HTML page) read a ``Replay`` and nothing else.
"""

from __future__ import annotations

from pydantic import BaseModel

from onsite.errors import UsageError
from onsite.knowledge import KnowledgeSet, RobotKnowledge
from onsite.occupancy import OccupancyMap
from onsite.pipeline import RunResult
from onsite.site import Room, Site
from onsite.viz.floorplan import FloorPlan, floor_plan
from onsite.viz.motion import Carry, Keyframe, carrying, track
from onsite.viz.runfile import check_viewable
from onsite.viz.site_map import MapLayer, map_layer


class Replay(BaseModel):
    """The run, where everything is, the object whose presence the heat layers show and the
    robots' own map, when there is one."""

    run: RunResult
    plan: FloorPlan
    knowledge: dict[str, RobotKnowledge]
    place_rooms: dict[str, dict[str, str | None]]
    tracks: dict[str, list[Keyframe]]
    carrying: dict[str, list[Carry]]
    object: str | None
    occupancy: MapLayer | None = None

    @property
    def end(self) -> float:
        """The last time anything happens (the makespan, at least one second)."""
        return max(self.run.makespan, 1.0)


def place_rooms(plan: FloorPlan, robot: str, knowledge: RobotKnowledge) -> dict[str, str | None]:
    """The room each of a robot's places stands for (by name, else by its mean), if any."""
    out: dict[str, str | None] = {}
    for p in knowledge.places:
        room = plan.resolve(robot, p.name)
        if room is None and p.mean is not None and len(p.mean) >= 2:
            room = _room_at(plan, robot, p.mean[0], p.mean[1])
        out[p.name] = room
    return out


def _room_at(plan: FloorPlan, robot: str, x: float, y: float) -> str | None:
    """The zone room whose outline holds a point given in the scenario's own frame."""
    for rid in plan.zones[plan.robots[robot].zone]:
        room = plan.rooms[rid]
        if Room(id=rid, polygon=room.outline).contains(x + room.shift[0], y + room.shift[1]):
            return rid
    return None


def default_object(run: RunResult) -> str | None:
    """The object the heat layers show by default: the first subtask's."""
    return run.subtasks[0].object if run.subtasks else None


def _layer(grid: OccupancyMap | MapLayer | None) -> MapLayer | None:
    return grid if grid is None or isinstance(grid, MapLayer) else map_layer(grid)


def build_replay(run: RunResult, site: Site, knowledge: KnowledgeSet,
                 obj: str | None = None, grid: OccupancyMap | MapLayer | None = None) -> Replay:
    """Lay out the site, move the robots along their traces and attach their knowledge. With the
    robots' map ``grid`` the rooms are drawn on it, each where the site puts it (floors are not
    laid side by side: the map is the robots' one frame); a ``MapLayer`` is taken as it is."""
    check_viewable(run)
    plan = floor_plan(site, apart=grid is None)
    unknown = [r for r in run.robots if r not in plan.robots]
    if unknown:
        raise UsageError(f"the run has robot(s) {', '.join(unknown)} that scenario {site.name} "
                         "lacks; give the scenario the run used", param="scenario")
    chosen = obj or default_object(run)
    end = max(run.makespan, 1.0)
    return Replay(
        run=run, plan=plan, knowledge={r: k for r, k in knowledge.items() if r in plan.robots},
        place_rooms={r: place_rooms(plan, r, k) for r, k in knowledge.items() if r in plan.robots},
        tracks={r: track(plan, r, t, end) for r, t in run.robots.items()},
        carrying={r: carrying(t) for r, t in run.robots.items()},
        object=chosen, occupancy=_layer(grid),
    )
