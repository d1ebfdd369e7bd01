"""The fleet runtime: every robot its own process over Zenoh, a world process, a coordinator.

The front door for a Python caller (names load on first use; Zenoh only when a session opens)::

    import asyncio, onsite
    from onsite.fleet import Fleet

    spec = onsite.RunSpec(instruction="Find an apple", planner=onsite.make_planner("grounded"))
    result = asyncio.run(onsite.run(spec, Fleet.local("default")))

``Fleet`` is the robot provider (``Fleet.local(name)`` finds a fleet ``onsite fleet up``
started here); ``serve_robot`` runs one robot process (``onsite robot serve``); ``fleet_up`` /
``fleet_down`` start and stop a local fleet; ``read_journal`` reads a run's journal back.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

from onsite.lazy import lazy

if TYPE_CHECKING:
    from onsite.fleet.coordinator import Fleet, FleetSession
    from onsite.fleet.journal import RunRecord, journal_path, read_journal
    from onsite.fleet.launcher import fleet_down, fleet_up
    from onsite.fleet.remote import RemoteRobotBackend
    from onsite.fleet.robot_process import RobotOptions, serve_robot
    from onsite.fleet.session import Endpoints
    from onsite.fleet.state_file import FleetState, read_state

_MODULES = {
    "onsite.fleet.coordinator": ["Fleet", "FleetSession"],
    "onsite.fleet.journal": ["RunRecord", "journal_path", "read_journal"],
    "onsite.fleet.launcher": ["fleet_down", "fleet_up"],
    "onsite.fleet.remote": ["RemoteRobotBackend"],
    "onsite.fleet.robot_process": ["RobotOptions", "serve_robot"],
    "onsite.fleet.session": ["Endpoints"],
    "onsite.fleet.state_file": ["FleetState", "read_state"],
}
__all__ = [
    "Endpoints", "Fleet", "FleetSession", "FleetState", "RemoteRobotBackend", "RobotOptions",
    "RunRecord", "fleet_down", "fleet_up", "journal_path", "read_journal", "read_state",
    "serve_robot",
]
__getattr__, __dir__ = lazy(__name__, {n: m for m, names in _MODULES.items() for n in names},
                            globals())
