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
    from onsite.fleet.manage.launcher import fleet_down, fleet_up
    from onsite.fleet.manage.state_file import FleetState, read_state
    from onsite.fleet.robot.robot_process import RobotOptions, serve_robot
    from onsite.fleet.run.coordinator import Fleet, FleetSession
    from onsite.fleet.run.journal import RunRecord, journal_path, read_journal
    from onsite.fleet.run.remote import RemoteRobotBackend
    from onsite.fleet.wire.session import Endpoints

_MODULES = {
    "onsite.fleet.run.coordinator": ["Fleet", "FleetSession"],
    "onsite.fleet.run.journal": ["RunRecord", "journal_path", "read_journal"],
    "onsite.fleet.manage.launcher": ["fleet_down", "fleet_up"],
    "onsite.fleet.run.remote": ["RemoteRobotBackend"],
    "onsite.fleet.robot.robot_process": ["RobotOptions", "serve_robot"],
    "onsite.fleet.wire.session": ["Endpoints"],
    "onsite.fleet.manage.state_file": ["FleetState", "read_state"],
}
__all__ = [
    "Endpoints", "Fleet", "FleetSession", "FleetState", "RemoteRobotBackend", "RobotOptions",
    "RunRecord", "fleet_down", "fleet_up", "journal_path", "read_journal", "read_state",
    "serve_robot",
]
__getattr__, __dir__ = lazy(__name__, {n: m for m, names in _MODULES.items() for n in names},
                            globals())
