"""What ``fleet up`` started, kept in ``<cache>/fleet/<name>.json`` for ``down``, ``status`` and ``reset``.

The file is written atomically (``onsite.files.write_atomic``: a temporary file, then a rename),
so a crash never leaves half a file; one that cannot be read anyway is reported in one line and replaced.
"""

from __future__ import annotations

import logging
from pathlib import Path

from pydantic import BaseModel, Field, ValidationError

from onsite.cache_dirs import cache_dir
from onsite.errors import UsageError, first_problem
from onsite.files import write_atomic
from onsite.fleet.wire.session import Links
from onsite.limits import MAX_PID

log = logging.getLogger(__name__)


class Process(BaseModel):
    """One started process: its role (``router``, ``world`` or a robot id), PID, command and log."""

    role: str
    pid: int = Field(ge=1, le=MAX_PID, strict=True)
    argv: list[str]
    log: str
    started: int | None = Field(default=None, ge=0, le=2**63 - 1, strict=True)
    """When it started (clock ticks after boot, ``/proc/PID/stat`` field 22): with the PID, it
    names this process alone; None where there is no ``/proc`` and in older files."""


class FleetState(BaseModel):
    """What ``fleet up`` started; ``endpoint`` lists the fleet's routers, comma-separated."""

    fleet: str
    endpoint: str
    scenario: str
    processes: list[Process]
    keys: str = ""
    """A secure fleet's keys folder (its certificates and Zenoh configs); "" when not secure."""
    links: Links = "hub"
    """How its processes are linked: through the router, or directly (``Endpoints.links``)."""
    token: str = ""
    """This start's own token, in every process's environment (``ONSITE_FLEET_PROCESS``);
    "" in older files."""

    @property
    def endpoints(self) -> tuple[str, ...]:
        """The fleet's router endpoints, in order."""
        return tuple(e for e in self.endpoint.split(",") if e)

    @property
    def robots(self) -> list[str]:
        """The ids of the robot processes it started (every role but the routers and the world)."""
        return [p.role for p in self.processes if p.role != "world" and not p.role.startswith("router")]


class StateFileError(UsageError):
    """A state file that cannot be read (truncated, edited by hand, another version's)."""


def state_path(fleet: str) -> Path:
    return cache_dir("fleet") / f"{fleet}.json"


def load_state(fleet: str) -> FleetState | None:
    """The fleet's state, None without a file; a file that does not parse raises StateFileError."""
    path = state_path(fleet)
    try:
        return FleetState.model_validate_json(path.read_bytes())
    except FileNotFoundError:
        return None
    except ValidationError as err:
        where, what = first_problem(err)
        raise StateFileError(f"fleet {fleet}: state file {path} is unreadable ({where}: {what})") from err
    except OSError as err:
        raise StateFileError(f"fleet {fleet}: state file {path} is unreadable ({err.strerror})") from err


def read_state(fleet: str) -> FleetState | None:
    """The fleet's state; an unreadable file is reported in one line and treated as absent."""
    try:
        return load_state(fleet)
    except StateFileError as err:
        log.warning("%s; ignored, the next fleet up replaces it", err)
        return None


def save_state(state: FleetState) -> FleetState:
    """Write the state file atomically, so a reader never sees half of it."""
    write_atomic(state_path(state.fleet), state.model_dump_json(indent=2), "fleet's state file")
    return state


def remove_state(fleet: str) -> None:
    state_path(fleet).unlink(missing_ok=True)
