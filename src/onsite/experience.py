"""What the robots saw during a run, as observation sessions their learner can use again.

Every successful navigation opens a session at the centre of the room reached, with the place
name the robot used as its word, and the objects it detected there before moving on. Appended
per robot to JSONL logs in the format of docs/observations.md, so that ``onsite learn
--observations`` improves the knowledge with use.
"""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path

from onsite import files
from onsite.errors import UsageError
from onsite.execution.trace import RobotTrace
from onsite.site import Site
from onsite.spatial_concepts.observations import Observation


def room_of(site: Site, robot: str, place: str) -> str | None:
    """The room a place name refers to (a room id, else a room word unique in the zone)."""
    if place in site.rooms:
        return place
    matches = [r for r in site.zone_of(robot).rooms if place in site.rooms[r].words]
    return matches[0] if len(matches) == 1 else None


def sessions(site: Site, robot: str, trace: RobotTrace) -> list[Observation]:
    """One session per room visit: its centre, the place word used and what was detected."""
    out: list[tuple[str, str, list[str]]] = []
    for step in trace.steps:
        if step.outcome != "succeeded":
            continue
        if step.skill == "navigation":
            room = room_of(site, robot, step.argument)
            if room is not None:
                out.append((room, step.argument, []))
        elif step.skill == "object_detection" and out:
            out[-1][2].append(step.argument)
    return [Observation(x=site.rooms[r].centre[0], y=site.rooms[r].centre[1], words=[w],
                        objects=objs) for r, w, objs in out]


def log_path(template: Path, robot: str) -> Path:
    """``obs.jsonl`` -> ``obs.ROBOT.jsonl``; a ``{robot}`` in the name is replaced instead."""
    if "{robot}" in template.name:
        return template.with_name(template.name.replace("{robot}", robot))
    return template.with_name(f"{template.stem}.{robot}{template.suffix or '.jsonl'}")


def check_log_template(template: Path, robots: Iterable[str] = ()) -> None:
    """Fail before a run whose observation logs could not be written (``robots``: whose logs,
    each refused when it is a symbolic link)."""
    for robot in robots:
        files.refuse_link(log_path(template, robot), "record_observations")
    if not template.parent.is_dir():
        raise UsageError(f"observation log {template}: folder {template.parent} does not "
                         f"exist; create it or give another path", param="record_observations")
    if template.is_dir():
        raise UsageError(f"observation log {template}: is a folder; give a file name like "
                         f"{template / 'observations.jsonl'}", param="record_observations")


def append_observations(site: Site, robots: dict[str, RobotTrace], template: Path) -> list[Path]:
    """Append each robot's sessions to its log; returns the files written."""
    written: list[Path] = []
    for robot, trace in robots.items():
        found = sessions(site, robot, trace)
        if not found:
            continue
        path = log_path(template, robot)
        try:
            with files.open_append(path, "observations", "record_observations") as f:
                f.writelines(o.to_json() + "\n" for o in found)
        except OSError as err:  # opening is a UsageError already; this is writing
            raise UsageError(f"{path}: cannot append observations ({err.strerror or err})",
                             param="record_observations") from err
        written.append(path)
    return written
