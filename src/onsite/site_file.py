"""A site file: the known side of a home (rooms, zones with doors and delivery rooms, robots,
object labels) and nothing of where any object is.

It is a scenario file without ``objects`` (their true rooms are the simulator's and the
benchmarks' only) and with ``labels`` instead: the objects the robots' detectors know, with
their aliases. A real robot served with ``--site`` takes its part of the home from it.
"""

from __future__ import annotations

import re
from pathlib import Path

from pydantic import Field, ValidationError

from onsite import limits
from onsite.errors import UsageError, first_problem
from onsite.limits import Id, Word
from onsite.scenario import ScenarioFile, ZoneSpec, _build, _Strict
from onsite.site import RobotSpec, Site


class SiteFile(_Strict):
    """The file format: a scenario's minus its objects, plus the detectors' labels."""

    name: str
    description: str = ""
    zones: list[ZoneSpec] = Field(max_length=limits.MAX_ZONES)
    robots: list[RobotSpec] = Field(max_length=limits.MAX_ROBOTS)
    labels: dict[Id, list[Word]] = Field(default_factory=dict, max_length=limits.MAX_OBJECTS)


def load_site(path: Path) -> Site:
    """Read and check a site file; anything wrong is one line naming the field."""
    source = str(path)
    if not path.is_file():
        raise UsageError(f"site file {source}: no such file", param="site")
    raw = limits.parse_yaml(limits.read_text_file(path, "site file", limits.MAX_SCENARIO_BYTES),
                            source)
    if not isinstance(raw, dict):
        raise UsageError(f"{source}: a site file is a YAML mapping with zones, robots, labels",
                         param="site")
    if "objects" in raw:
        raise UsageError(f"{source}: a site file says nothing of where objects are (objects: is a "
                         "scenario's, for the simulator); list the objects the robots know under "
                         "labels:", param="site")
    limits.check_shape(raw, source)
    try:
        spec = SiteFile.model_validate(raw)
    except ValidationError as err:
        where, msg = first_problem(err)
        where = re.sub(r"\.function-\w+\[[^\]]*\]", "", where)
        raise UsageError(limits.one_line(f"{source}: {where}: {msg}"), param="site") from err
    as_scenario = ScenarioFile(name=spec.name, description=spec.description, zones=spec.zones,
                               robots=spec.robots, objects=[])
    site = _build(as_scenario, source).site
    return site.model_copy(update={"labels": {k: list(v) for k, v in spec.labels.items()}})
